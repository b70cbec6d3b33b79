# libFuzzer targets (LEGSYNC_BUILD_FUZZERS, clang only; scripts/fuzz.sh builds and runs them).
# The project's code is built with -fsanitize=fuzzer-no-link and LEGSYNC_SANITIZE (the top
# CMakeLists.txt); the fuzzers add libFuzzer's main.
function(legsync_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE legsync::legsync legsync_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

legsync_fuzzer(scenario_reader_fuzzer scenario_reader_fuzzer.cpp)
# The recording readers (include/legsync/trajectory/recording.hpp) once they are implemented.
if(EXISTS ${PROJECT_SOURCE_DIR}/src/trajectory/recording.cpp)
  legsync_fuzzer(recording_reader_fuzzer recording_reader_fuzzer.cpp)
endif()

# Not a libFuzzer target: toml++'s whitespace test on every code point outside the stand-ins'
# ranges, and the seeds with each troublesome character at every position (see the file), built
# with the same sanitizers; scripts/fuzz.sh runs it before the fuzzers.
add_executable(toml_guard_sweep toml_guard_sweep.cpp)
# It calls the library's internal parse_toml_text (src/io/toml_text.hpp), with toml++ header-only
# as the library is built here.
target_include_directories(toml_guard_sweep PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(toml_guard_sweep PRIVATE legsync::legsync legsync_toml_header_only legsync_warnings)
set_target_properties(toml_guard_sweep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
