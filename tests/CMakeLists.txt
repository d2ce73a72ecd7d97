# Where the checkout and the built programs are (tests/paths.hpp), for every test executable.
add_library(windlog_test_paths STATIC paths.cpp)
target_include_directories(windlog_test_paths PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(windlog_test_paths PRIVATE
  WINDLOG_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WINDLOG_TEST_WINDLOGD="$<TARGET_FILE:windlogd>"
  WINDLOG_TEST_SIM="$<TARGET_FILE:am4204-sim>"
  WINDLOG_TEST_WINDLOG="$<TARGET_FILE:windlog>")

# Integration tests: real processes on loopback (am4204-sim -> windlogd -> database -> WebSocket
# stream). The harness (harness.hpp) starts and bounds the processes; its Beast client code is
# compiled once, in windlog_test_harness, and every integration, fault and WebSocket session
# test links it.
add_library(windlog_test_harness STATIC harness.cpp)
target_include_directories(windlog_test_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(windlog_test_harness PUBLIC windlog_test_paths nlohmann_json::nlohmann_json
  Threads::Threads PRIVATE windlog_net windlog_warnings)
target_compile_definitions(windlog_test_harness PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
# The tests run the built programs. The TSan build runs none of the tests that start windlog
# (the tsan test preset's filter), so it does not build the command-line tool, which is as large
# as the daemon.
if(WINDLOG_SANITIZE_THREAD)
  add_dependencies(windlog_test_harness windlogd am4204-sim)
else()
  add_dependencies(windlog_test_harness windlogd am4204-sim windlog)
endif()

windlog_add_tests(NAME integration_tests DEPS windlog_test_harness windlog_daemon windlog_store
  windlog_wind windlog_protocol)
# The fault suite: label `fault`, short sizes under ctest, full with scripts/faults.
add_subdirectory(fault)
add_subdirectory(sanitizer)

# The MQTT tests: a real mosquitto on loopback (broker.hpp) against windlogd and windlog collect.
add_library(windlog_test_broker STATIC broker.cpp)
target_include_directories(windlog_test_broker PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(windlog_test_broker PUBLIC windlog_test_harness windlog_mqtt
  PRIVATE windlog_warnings)
add_subdirectory(mqtt)
