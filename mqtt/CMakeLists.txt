# windlog_mqtt: the broker side (libmosquitto): URLs and topics, the never-blocking publisher,
# the subscriber of windlog collect, the payloads they share and Home Assistant discovery.
# Depends on common only; the daemon and the CLI fill its plain structs.
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
windlog_module(windlog_mqtt DEPS windlog_common PkgConfig::MOSQUITTO nlohmann_json::nlohmann_json
  Threads::Threads)
windlog_add_tests(NAME mqtt_tests DEPS windlog_mqtt)
