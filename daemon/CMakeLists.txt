# windlogd. Libraries follow the data path; Beast is confined to server/.
#   windlog_daemon_base: config, logging, sd_notify
#   server/    listener, HTTP, WebSocket sessions, stream hub, static files
#   windlog_daemon: ingest (serial or --replay), refit, live field, app wiring; windlogd_main.cpp
#   is the executable
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)

windlog_module(windlog_daemon_base
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/log.cpp ${CMAKE_CURRENT_SOURCE_DIR}/notify.cpp
  DEPS windlog_common PkgConfig::SYSTEMD fmt::fmt)
windlog_module(windlog_daemon_config
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/config.cpp ${CMAKE_CURRENT_SOURCE_DIR}/config_options.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/mqtt_options.cpp
  DEPS windlog_daemon_base windlog_protocol windlog_wind windlog_lutron windlog_mqtt
       Boost::program_options)

add_subdirectory(server)

# The daemon's core: ingest, refit, live field, API and wiring.
set(core_sources app.cpp app_hooks.cpp app_lifecycle.cpp app_replay.cpp api.cpp fit_json.cpp
  high_band.cpp ingest.cpp live_field.cpp live_model.cpp mqtt_bridge.cpp refit.cpp replay_file.cpp
  replay_source.cpp)
list(TRANSFORM core_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
windlog_version_sources(${CMAKE_CURRENT_SOURCE_DIR}/api.cpp)  # kVersion
windlog_module(windlog_daemon SOURCES ${core_sources}
  DEPS windlog_daemon_config windlog_daemon_server windlog_wind windlog_store windlog_serial
       windlog_discovery windlog_lutron nlohmann_json::nlohmann_json Threads::Threads)

add_executable(windlogd windlogd_main.cpp)
target_link_libraries(windlogd PRIVATE windlog_daemon windlog_warnings)
target_compile_definitions(windlogd PRIVATE
  WINDLOGD_INSTALL_WEB_ROOT="${CMAKE_INSTALL_FULL_DATADIR}/windlogd/web"
  WINDLOGD_SOURCE_WEB_ROOT="${PROJECT_SOURCE_DIR}/web")
# In bin beside windlog, not sbin: the operator runs `windlogd --check-config` and --version
# as any user; the unit names the installed path (systemd/CMakeLists.txt).
install(TARGETS windlogd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

windlog_add_tests(NAME daemon_tests DEPS windlog_daemon)
