# windlog: the command-line tool. CLI11 is a heavy header, so only main.cpp includes it; each
# subcommand lives in its own cmd_*.cpp behind the plain option structs of commands.hpp.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/output*.cpp)
add_executable(windlog main.cpp ${cli_sources})
target_include_directories(windlog PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(windlog PRIVATE windlog_wind CLI11::CLI11 nlohmann_json::nlohmann_json
  fmt::fmt windlog_warnings)
install(TARGETS windlog RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
windlog_add_tests(DEPS windlog_wind nlohmann_json::nlohmann_json)
