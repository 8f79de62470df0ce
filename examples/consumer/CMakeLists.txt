# A project that uses an installed frictionctl through its CMake package.
cmake_minimum_required(VERSION 3.20)
project(frictionctl_consumer LANGUAGES CXX)

find_package(frictionctl REQUIRED)

add_executable(consumer main.cpp)
# frictionctl::frictionctl is the header-only core; frictionctl::sim adds CVODE and I/O.
target_link_libraries(consumer PRIVATE frictionctl::sim)
