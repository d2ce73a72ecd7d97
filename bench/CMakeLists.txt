# One Google Benchmark program per bench_*.cpp. Speed targets are checked here, never by timed
# unit tests. scripts/bench runs them beside the Python baselines.
find_package(benchmark REQUIRED)

# Shared inputs of the benchmarks: the seeded paper-case windows that the C++ refit
# benchmark and bench/baseline_refit.py both fit, and the tool that writes them to a file.
add_library(windlog_bench_support STATIC support/paper_windows.cpp)
target_include_directories(windlog_bench_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(windlog_bench_support PUBLIC windlog_wind PRIVATE
  nlohmann_json::nlohmann_json windlog_warnings)
add_executable(write_bench_windows support/write_windows_main.cpp)
target_link_libraries(write_bench_windows PRIVATE windlog_bench_support windlog_warnings)

file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE windlog_wind benchmark::benchmark benchmark::benchmark_main
    windlog_bench_support windlog_warnings)
endforeach()
# The store benchmark measures the recording database on `windlog import/export`'s
# code paths.
target_link_libraries(bench_store PRIVATE windlog_store)
# The box benchmark includes writing the .bts, as TurbSim's time does.
target_link_libraries(bench_box PRIVATE windlog_boxfile)

add_subdirectory(loadgen)

# The out-of-sample study behind the prior's defaults (docs/science.md, "Choosing the prior").
add_executable(validate_study validate_study.cpp)
target_link_libraries(validate_study PRIVATE windlog_wind nlohmann_json::nlohmann_json
  windlog_warnings)

# The client side of scripts/bench-mqtt: counts what a fleet of windlogd publishes, and measures
# publish -> receive latency with the daemon's own mqtt::Publisher and mqtt::Subscriber.
add_executable(mqtt_fleet mqtt_fleet.cpp)
target_link_libraries(mqtt_fleet PRIVATE windlog_mqtt nlohmann_json::nlohmann_json
  windlog_warnings)
