# Google Benchmark programs: one per bench/*.cpp (bench_<topic>.cpp). Python benchmarks
# (bench/*.py) compare against scipy in the same run; `make bench` runs both kinds.
frictionctl_require(benchmark libbenchmark-dev)
file(GLOB FRICTIONCTL_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(_src IN LISTS FRICTIONCTL_BENCH_SOURCES)
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(${_name} "${_src}")
  target_link_libraries(${_name} PRIVATE frictionctl::sim benchmark::benchmark)
endforeach()
