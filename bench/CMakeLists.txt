# One Google Benchmark program per bench_*.cpp. Speed targets are checked here, never by timed
# unit tests. scripts/bench (issue #7) runs them beside the Python baselines.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE windlog_wind benchmark::benchmark benchmark::benchmark_main
    windlog_warnings)
endforeach()
