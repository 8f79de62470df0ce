# A plant and a friction model of one's own, made available to loop descriptions with one call
# each, against an installed frictionctl. The test suite builds and runs it (ctest: package.custom_parts).
cmake_minimum_required(VERSION 3.20)
project(frictionctl_custom_parts LANGUAGES CXX)

find_package(frictionctl REQUIRED)

add_executable(custom_parts main.cpp)
target_link_libraries(custom_parts PRIVATE frictionctl::sim)
