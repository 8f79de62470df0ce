frictionctl_require(doctest doctest-dev 2.4)
include(doctest)

# All C++ unit tests in one doctest binary; every TEST_CASE becomes a ctest test.
file(GLOB FRICTIONCTL_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/*.cpp")
add_executable(frictionctl_tests ${FRICTIONCTL_TEST_SOURCES})
target_link_libraries(frictionctl_tests PRIVATE frictionctl::sim doctest::doctest)
# src/ for the internal headers tested directly (cvode_kernels.hpp).
target_include_directories(frictionctl_tests PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_compile_options(frictionctl_tests PRIVATE ${FRICTIONCTL_WARNINGS})
doctest_discover_tests(frictionctl_tests)
# ... and a name that ctest would split (a ';' in it) fails here, instead of passing unrun.
add_test(NAME doctest.test_case_names
         COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:frictionctl_tests> -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/doctest_names.cmake)

# A bounded random-input run over the config/--set parsers and the CSV reader (tests/fuzz): a few
# seconds here; run build/tests/fuzz_inputs --iterations N --seed S for longer.
add_executable(fuzz_inputs "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_inputs.cpp")
target_link_libraries(fuzz_inputs PRIVATE frictionctl::sim)
target_compile_options(fuzz_inputs PRIVATE ${FRICTIONCTL_WARNINGS})
add_test(NAME fuzz.inputs COMMAND fuzz_inputs --iterations 3000 --seed 1)

# The embedded build: every core header in one translation unit, compiled for float with
# exceptions and RTTI off. Building it is the first half of the test; running it the second.
# One program per file in embedded/ (embedded_<layer>.cpp).
file(GLOB FRICTIONCTL_EMBEDDED_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/embedded/*.cpp")
foreach(_src IN LISTS FRICTIONCTL_EMBEDDED_SOURCES)
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(${_name} "${_src}")
  target_link_libraries(${_name} PRIVATE frictionctl::frictionctl)
  target_compile_options(${_name} PRIVATE -fno-exceptions -fno-rtti ${FRICTIONCTL_WARNINGS})
  add_test(NAME embedded.${_name} COMMAND ${_name})
endforeach()

# The installed CMake package: install the dev component to a scratch prefix, then configure,
# build and run examples/consumer against it with find_package(frictionctl).
add_test(NAME package.find_package_consumer
         COMMAND ${CMAKE_COMMAND}
           -DBUILD_DIR=${PROJECT_BINARY_DIR}
           -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/consumer
           -DWORK_DIR=${PROJECT_BINARY_DIR}/consumer-check
           -DGENERATOR=${CMAKE_GENERATOR}
           -DCXX=${CMAKE_CXX_COMPILER}
           -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/consumer.cmake)

# A plant and a friction model of one's own, registered for loop descriptions
# (examples/custom_parts), built against a fresh install.
add_test(NAME package.custom_parts
         COMMAND ${CMAKE_COMMAND}
           -DBUILD_DIR=${PROJECT_BINARY_DIR}
           -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/custom_parts
           -DWORK_DIR=${PROJECT_BINARY_DIR}/custom-parts-check
           -DGENERATOR=${CMAKE_GENERATOR}
           -DCXX=${CMAKE_CXX_COMPILER}
           -DEXE=custom_parts
           -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/consumer.cmake)

# The header-only core outside CMake: the umbrella header compiles with only the include
# directory and Eigen's on the command line (nothing generated, nothing linked).
add_test(NAME header_only.umbrella_without_cmake
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only
           -I ${PROJECT_SOURCE_DIR}/include -I ${EIGEN3_INCLUDE_DIR}
           ${CMAKE_CURRENT_SOURCE_DIR}/header_only/umbrella.cpp)
