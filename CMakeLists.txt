cmake_minimum_required(VERSION 3.20)

# One version for C++, Python and the CLI: the one in pyproject.toml.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _fc_version_line REGEX "^version = \"[0-9.]+\"")
string(REGEX REPLACE "^version = \"([0-9.]+)\"" "\\1" FRICTIONCTL_VERSION "${_fc_version_line}")
project(frictionctl VERSION ${FRICTIONCTL_VERSION} LANGUAGES CXX)

option(FRICTIONCTL_BUILD_TESTS "Build the doctest suite and register it with ctest" ON)
option(FRICTIONCTL_BUILD_PYTHON "Build the pybind11 module frictionctl._core" OFF)
option(FRICTIONCTL_BUILD_BENCH "Build the Google Benchmark programs under bench/" OFF)
option(FRICTIONCTL_BUILD_CLI "Build the frictionctl command-line program" ON)
# Linking the C++ runtime into the program halves its start (about 2 ms of symbol binding and
# relocations in libstdc++; docs/benchmarks.md). Off under sanitizers, whose allocator hooks need
# the shared runtime.
option(FRICTIONCTL_STATIC_RUNTIME "Link libstdc++ and libgcc statically into the frictionctl program" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# System libraries, from Debian (scripts/install-deps); a missing one stops with one line naming its package.
include(cmake/frictionctl_require.cmake)
frictionctl_require(Eigen3 libeigen3-dev 3.4 NO_MODULE)
frictionctl_require(SUNDIALS libsundials-dev COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense)
frictionctl_require(nlohmann_json nlohmann-json3-dev 3.9)
find_package(Threads REQUIRED)  # sweeps run in worker threads

set(FRICTIONCTL_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# ---- header-only core: frictionctl::frictionctl --------------------------------------------
# version.hpp is a plain header (the core must compile without CMake); it must say what
# pyproject.toml says.
file(STRINGS include/frictionctl/version.hpp _fc_header_version REGEX "^#define FRICTIONCTL_VERSION")
set(_fc_expected_version
  "#define FRICTIONCTL_VERSION \"${PROJECT_VERSION}\""
  "#define FRICTIONCTL_VERSION_MAJOR ${PROJECT_VERSION_MAJOR}"
  "#define FRICTIONCTL_VERSION_MINOR ${PROJECT_VERSION_MINOR}"
  "#define FRICTIONCTL_VERSION_PATCH ${PROJECT_VERSION_PATCH}")
if(NOT _fc_header_version STREQUAL _fc_expected_version)
  message(FATAL_ERROR "include/frictionctl/version.hpp does not say version ${PROJECT_VERSION} (pyproject.toml's): update its four FRICTIONCTL_VERSION macros")
endif()

add_library(frictionctl_headers INTERFACE)
add_library(frictionctl::frictionctl ALIAS frictionctl_headers)
set_target_properties(frictionctl_headers PROPERTIES EXPORT_NAME frictionctl)
target_include_directories(frictionctl_headers INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(frictionctl_headers INTERFACE Eigen3::Eigen)
target_compile_features(frictionctl_headers INTERFACE cxx_std_17)

# ---- compiled part: CVODE wrapper, scenarios, CSV/JSON I/O: frictionctl::sim ----------------
file(GLOB FRICTIONCTL_SIM_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/*.cpp")
add_library(frictionctl_sim STATIC ${FRICTIONCTL_SIM_SOURCES})
add_library(frictionctl::sim ALIAS frictionctl_sim)
set_target_properties(frictionctl_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME frictionctl_sim)
target_link_libraries(frictionctl_sim
  PUBLIC frictionctl::frictionctl SUNDIALS::cvode SUNDIALS::nvecserial
         SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(frictionctl_sim PRIVATE ${FRICTIONCTL_WARNINGS})

# ---- command-line program ------------------------------------------------------------------
if(FRICTIONCTL_BUILD_CLI)
  # Only the program needs CLI11; the Python module and the libraries build without it
  # (-DFRICTIONCTL_BUILD_CLI=OFF, or pip install . -C cmake.define.FRICTIONCTL_BUILD_CLI=OFF).
  find_package(CLI11 2.1 QUIET)
  if(NOT CLI11_FOUND)
    message(FATAL_ERROR " frictionctl's command-line program needs CLI11, which CMake did not find: install the Debian package libcli11-dev (apt-get install libcli11-dev, or scripts/install-deps), or build without the program: -DFRICTIONCTL_BUILD_CLI=OFF (pip install . -C cmake.define.FRICTIONCTL_BUILD_CLI=OFF)")
  endif()
  file(GLOB FRICTIONCTL_CLI_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/apps/*.cpp")
  add_executable(frictionctl_cli ${FRICTIONCTL_CLI_SOURCES})
  set_target_properties(frictionctl_cli PROPERTIES OUTPUT_NAME frictionctl)
  target_link_libraries(frictionctl_cli PRIVATE frictionctl::sim CLI11::CLI11)
  target_compile_options(frictionctl_cli PRIVATE ${FRICTIONCTL_WARNINGS})
  if(FRICTIONCTL_STATIC_RUNTIME AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    target_link_options(frictionctl_cli PRIVATE -static-libstdc++ -static-libgcc)
  endif()
endif()

# ---- Python module frictionctl._core -------------------------------------------------------
if(FRICTIONCTL_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  if(NOT pybind11_DIR)
    execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                    OUTPUT_VARIABLE _pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(_pybind11_dir)
      set(pybind11_DIR "${_pybind11_dir}")
    endif()
  endif()
  find_package(pybind11 2.12 CONFIG QUIET)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "the Python module needs pybind11 >= 2.12 for ${Python_EXECUTABLE}: pip install \"pybind11>=2.12\" (pip install . brings it itself)")
  endif()
  file(GLOB FRICTIONCTL_BINDING_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/python/src/*.cpp")
  pybind11_add_module(_core MODULE ${FRICTIONCTL_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE frictionctl::sim)
  target_compile_options(_core PRIVATE -Wall -Wextra)
  if(NOT SKBUILD)
    # Developer builds without pip: build/python is an importable copy of the package
    # (PYTHONPATH=build/python); the .py files are links to the sources.
    set(_pkg "${PROJECT_BINARY_DIR}/python/frictionctl")
    set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${_pkg}")
    file(GLOB _py_sources CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/python/frictionctl/*.py")
    file(MAKE_DIRECTORY "${_pkg}")
    foreach(_f IN LISTS _py_sources)
      get_filename_component(_n "${_f}" NAME)
      file(CREATE_LINK "${_f}" "${_pkg}/${_n}" SYMBOLIC)
    endforeach()
  endif()
endif()

# ---- tests and benchmarks ------------------------------------------------------------------
if(FRICTIONCTL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FRICTIONCTL_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- install -------------------------------------------------------------------------------
# Component "python": what the wheel carries (module and CLI). Component "dev": headers, the
# static library and the CMake package, for C++ users (`cmake --install build --component dev`).
if(SKBUILD)
  if(FRICTIONCTL_BUILD_PYTHON)
    install(TARGETS _core LIBRARY DESTINATION frictionctl COMPONENT python)
  endif()
  if(FRICTIONCTL_BUILD_CLI)
    install(TARGETS frictionctl_cli RUNTIME DESTINATION "${SKBUILD_SCRIPTS_DIR}" COMPONENT python)
  endif()
elseif(FRICTIONCTL_BUILD_CLI)
  install(TARGETS frictionctl_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT dev)
endif()

install(DIRECTORY include/frictionctl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
        FILES_MATCHING PATTERN "*.hpp")
install(TARGETS frictionctl_headers frictionctl_sim EXPORT frictionctlTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
set(FRICTIONCTL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/frictionctl)
install(EXPORT frictionctlTargets NAMESPACE frictionctl:: DESTINATION ${FRICTIONCTL_CMAKE_DIR}
        COMPONENT dev)
configure_package_config_file(cmake/frictionctlConfig.cmake.in
  "${PROJECT_BINARY_DIR}/frictionctlConfig.cmake" INSTALL_DESTINATION ${FRICTIONCTL_CMAKE_DIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/frictionctlConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/frictionctlConfig.cmake"
              "${PROJECT_BINARY_DIR}/frictionctlConfigVersion.cmake"
        DESTINATION ${FRICTIONCTL_CMAKE_DIR} COMPONENT dev)
