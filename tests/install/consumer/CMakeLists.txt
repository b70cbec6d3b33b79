# A project that uses an installed legsync as a user's would: find_package and the
# exported legsync::legsync target, nothing else.
cmake_minimum_required(VERSION 3.22)
project(legsync_consumer LANGUAGES CXX)
find_package(legsync 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE legsync::legsync)
