# A project that uses an installed legsync as a user's would: find_package and the
# exported legsync::legsync and legsync::legsync_c targets, nothing else.
cmake_minimum_required(VERSION 3.22)
project(legsync_consumer LANGUAGES C CXX)
find_package(legsync 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE legsync::legsync)
# The C ABI from a C99 program, linked against the installed shared legsync::legsync_c.
add_executable(c_consumer ${CMAKE_CURRENT_SOURCE_DIR}/../../c_api/c_consumer.c)
set_target_properties(c_consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c_consumer PRIVATE -Wall -Wextra -pedantic-errors)
target_link_libraries(c_consumer PRIVATE legsync::legsync_c $<$<PLATFORM_ID:Linux>:m>)
