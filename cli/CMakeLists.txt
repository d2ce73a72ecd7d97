# windlog: the command-line tool. CLI11 is a heavy header, so only main.cpp includes it; each
# subcommand lives in its own cmd_*.cpp behind the plain option structs of commands.hpp; the
# plumbing they share is listed by name.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(windlog main.cpp store_cli.cpp prior_options.cpp box_session.cpp ${cli_sources})
target_include_directories(windlog PRIVATE ${PROJECT_SOURCE_DIR})
windlog_version_sources(main.cpp)  # --version
target_link_libraries(windlog PRIVATE windlog_wind windlog_boxfile windlog_store windlog_lutron windlog_serial
  windlog_discovery CLI11::CLI11
  nlohmann_json::nlohmann_json fmt::fmt windlog_warnings)
# `windlog refit` converts its fits with the daemon's daemon::fit_row(), so that a refitted
# session holds exactly the rows windlogd stores.
target_link_libraries(windlog PRIVATE windlog_daemon)
# `windlog subscribe` speaks protocol v1 through the protocol library, over Beast.
target_link_libraries(windlog PRIVATE windlog_protocol windlog_net Threads::Threads)
# `windlog collect` subscribes through the MQTT library; its archive rules are a library of their
# own so that cli_tests exercise them without a broker.
add_library(windlog_collect_archive STATIC collect_archive.cpp)
target_include_directories(windlog_collect_archive PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(windlog_collect_archive PUBLIC windlog_store windlog_mqtt
  PRIVATE windlog_warnings)
target_link_libraries(windlog PRIVATE windlog_collect_archive windlog_mqtt)
install(TARGETS windlog RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
windlog_add_tests(NAME cli_tests DEPS windlog_wind windlog_store windlog_boxfile
  windlog_collect_archive nlohmann_json::nlohmann_json)
if(TARGET cli_tests)
  add_dependencies(cli_tests windlog am4204-sim)  # they run the built binaries
endif()
