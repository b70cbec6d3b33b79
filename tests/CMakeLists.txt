find_package(GTest REQUIRED)
include(GoogleTest)

set(LEGSYNC_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

# One test binary per module, mirroring include/legsync/<module>.
function(legsync_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE legsync::legsync GTest::gtest GTest::gtest_main legsync_warnings)
  target_compile_definitions(${name} PRIVATE LEGSYNC_TEST_DATA="${LEGSYNC_TEST_DATA}"
                                             LEGSYNC_GAIT_DATA="${PROJECT_SOURCE_DIR}/data/gait"
                                             LEGSYNC_SCENARIOS="${PROJECT_SOURCE_DIR}/scenarios"
                                             LEGSYNC_CLI="$<TARGET_FILE:legsync_cli>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# A binary of its own whose global operator new counts allocations (common/allocation_counter.hpp),
# for the tests that prove a real-time path never allocates.
function(legsync_allocation_test name)
  legsync_test(${name} ${ARGN} common/allocation_counter.cpp)
endfunction()

legsync_test(model_tests model/dynamics_test.cpp model/kinematics_test.cpp model/leg_model_test.cpp
                         model/leg_data_test.cpp model/joint_trig_test.cpp)
legsync_allocation_test(allocation_tests model/allocation_test.cpp)
if(LEGSYNC_MUJOCO_TESTS)
  find_package(mujoco REQUIRED)
  legsync_test(mujoco_tests model/mujoco_test.cpp)
  target_link_libraries(mujoco_tests PRIVATE mujoco::mujoco)
endif()
legsync_test(trajectory_tests trajectory/circle_test.cpp trajectory/recording_test.cpp
                              trajectory/recorded_test.cpp)
target_link_libraries(trajectory_tests PRIVATE GTest::gmock)
legsync_allocation_test(trajectory_allocation_tests trajectory/recorded_allocation_test.cpp)
legsync_test(control_tests control/sliding_mode_test.cpp control/gain_design_test.cpp
                           control/controller_test.cpp)
legsync_allocation_test(controller_allocation_tests control/controller_allocation_test.cpp)
legsync_test(sim_tests sim/dormand_prince_test.cpp sim/runge_kutta4_test.cpp sim/energy_test.cpp
                       sim/reference_test.cpp sim/paper_test.cpp sim/closed_loop_jacobian_test.cpp
                       sim/rosenbrock23_test.cpp sim/rodas4_test.cpp sim/stiffness_test.cpp
                       sim/recorded_run_test.cpp sim/sampled_simulation_test.cpp sim/divergence_test.cpp
                       sim/rosenbrock_matrix_test.cpp sim/rodas3_test.cpp sim/observe_test.cpp
                       sim/large_page_allocator_test.cpp sim/shared_trajectory_test.cpp)
target_link_libraries(sim_tests PRIVATE nlohmann_json::nlohmann_json GTest::gmock)
legsync_allocation_test(realtime_allocation_tests realtime/controller_loop_allocation_test.cpp)
legsync_test(sensing_tests sensing/random_test.cpp sensing/sensor_test.cpp sensing/levant_differentiator_test.cpp
                           sensing/actuator_test.cpp sensing/watchdog_test.cpp)
legsync_allocation_test(sensing_allocation_tests sensing/sensing_allocation_test.cpp)
legsync_test(sync_tests sync/period_estimator_test.cpp sync/delay_line_test.cpp sync/gait_recordings_test.cpp)
target_compile_definitions(sync_tests PRIVATE LEGSYNC_GAIT_DATA="${PROJECT_SOURCE_DIR}/data/gait")
legsync_allocation_test(sync_allocation_tests sync/sync_allocation_test.cpp)
legsync_test(metrics_tests metrics/sync_metrics_test.cpp metrics/gait_metrics_test.cpp)
legsync_test(io_tests io/scenario_reader_test.cpp io/timeseries_csv_test.cpp io/timeseries_npy_test.cpp
              io/summary_json_test.cpp)
target_link_libraries(io_tests PRIVATE nlohmann_json::nlohmann_json)
legsync_test(sweep_tests sweep/sweep_spec_test.cpp sweep/run_sweep_test.cpp)
if(LEGSYNC_BUILD_APPS)
  # `legsync sweep` as a process: killed and resumed, its figures, and under mpirun.
  target_sources(sweep_tests PRIVATE sweep/sweep_cli_test.cpp)
  add_dependencies(sweep_tests legsync_cli)
  if(LEGSYNC_WITH_MPI)
    target_compile_definitions(sweep_tests PRIVATE LEGSYNC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
endif()
# The C ABI from a C99 program; install_consumer runs it again against the installed library.
add_executable(c_api_consumer c_api/c_consumer.c)
set_target_properties(c_api_consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c_api_consumer PRIVATE -pedantic-errors)
target_link_libraries(c_api_consumer PRIVATE legsync::legsync_c legsync_warnings $<$<PLATFORM_ID:Linux>:m>)
add_test(NAME c_api_consumer COMMAND c_api_consumer ${PROJECT_SOURCE_DIR}/scenarios/paper.toml)
if(LEGSYNC_BUILD_APPS)
  legsync_test(cli_tests cli/cli_test.cpp cli/bench_test.cpp cli/loop_test.cpp cli/run_failure_test.cpp)
  target_link_libraries(cli_tests PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_tests PRIVATE LEGSYNC_HAVE_BENCH=$<TARGET_EXISTS:legsync_bench_core>)
  add_dependencies(cli_tests legsync_cli)
endif()

# The Python module (docs/python.md), by pytest under the Python it was built for.
if(LEGSYNC_BUILD_PYTHON)
  set(python_test_environment
      "PYTHONPATH=$<TARGET_FILE_DIR:legsync_python>" "LEGSYNC_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "PYTHONDONTWRITEBYTECODE=1")
  if(LEGSYNC_BUILD_APPS)
    list(APPEND python_test_environment "LEGSYNC_CLI=$<TARGET_FILE:legsync_cli>")
  endif()
  if(LEGSYNC_SANITIZE MATCHES "address")
    # A sanitized module in an unsanitized interpreter: the runtime must be loaded first, and
    # the interpreter's own allocations are not leaks of ours. The C++ runtime is preloaded
    # with it: ASan resolves the real __cxa_throw when it starts, and without libstdc++ in the
    # process by then the module's first exception aborts ("real___cxa_throw != 0").
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      set(asan_library libasan.so)
    else()
      set(asan_library libclang_rt.asan-${CMAKE_SYSTEM_PROCESSOR}.so)
    endif()
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${asan_library} OUTPUT_VARIABLE asan_runtime
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so OUTPUT_VARIABLE cxx_runtime
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND python_test_environment "LD_PRELOAD=${asan_runtime} ${cxx_runtime}" "ASAN_OPTIONS=detect_leaks=0")
  endif()
  add_test(NAME python_tests COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                     ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_tests PROPERTIES ENVIRONMENT "${python_test_environment}" TIMEOUT 300)
endif()

# The installed, exported legsync::legsync target works for a consumer project.
add_test(NAME install_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_test
                 -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)

# Every C++ file is clang-formatted (.clang-format).
find_program(CLANG_FORMAT NAMES clang-format clang-format-14)
if(CLANG_FORMAT)
  file(GLOB_RECURSE formatted_sources CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/include/*.hpp ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/apps/*.cpp
       ${PROJECT_SOURCE_DIR}/apps/*.hpp ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.hpp
       ${PROJECT_SOURCE_DIR}/bench/*.cpp ${PROJECT_SOURCE_DIR}/bench/*.hpp ${PROJECT_SOURCE_DIR}/fuzz/*.cpp
       ${PROJECT_SOURCE_DIR}/python/*.cpp)
  add_test(NAME clang_format COMMAND ${CLANG_FORMAT} --dry-run --Werror ${formatted_sources})
endif()
# The prosthesis chain on the recorded running files, scored against the data README.
legsync_test(prosthesis_tests prosthesis/gait_score_test.cpp prosthesis/prosthesis_run_test.cpp)
target_link_libraries(prosthesis_tests PRIVATE GTest::gmock)
