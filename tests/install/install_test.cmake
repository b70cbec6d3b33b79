# Installs the built project into a scratch prefix, then configures, builds and runs
# tests/install/consumer against it (ctest test "install_consumer").
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD}" --prefix "${WORK}/prefix"
                RESULT_VARIABLE result OUTPUT_QUIET)
if(result)
  message(FATAL_ERROR "cmake --install failed: ${result}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE}" -B "${WORK}/build" -DCMAKE_BUILD_TYPE=Release
                        "-DCMAKE_PREFIX_PATH=${WORK}/prefix" RESULT_VARIABLE result)
if(result)
  message(FATAL_ERROR "configuring the consumer against the installed legsync failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${WORK}/build" RESULT_VARIABLE result)
if(result)
  message(FATAL_ERROR "building the consumer failed")
endif()
execute_process(COMMAND "${WORK}/build/consumer" RESULT_VARIABLE result)
if(result)
  message(FATAL_ERROR "the consumer failed: ${result}")
endif()
execute_process(COMMAND "${WORK}/build/c_consumer" "${SOURCE}/../../../scenarios/paper.toml"
                RESULT_VARIABLE result)
if(result)
  message(FATAL_ERROR "the C consumer (legsync::legsync_c) failed: ${result}")
endif()
if(NOT EXISTS "${WORK}/prefix/bin/legsync")
  message(FATAL_ERROR "the legsync command was not installed")
endif()
