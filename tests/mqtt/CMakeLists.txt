# windlogd and windlog collect against a real mosquitto broker on loopback. Each test starts its
# own broker on a free port, so they run in parallel like the other integration tests.
windlog_add_tests(NAME mqtt_integration_tests DEPS windlog_test_broker windlog_store
  nlohmann_json::nlohmann_json TIMEOUT 120)
if(TARGET mqtt_integration_tests AND NOT WINDLOG_SANITIZE_THREAD)
  add_dependencies(mqtt_integration_tests windlog)  # collect's tests run it (not under TSan)
endif()
