# The fault suite (issue #8, docs/operations.md "Fault suite"): real processes on loopback
# under unplugs, line noise, SIGKILL, a full disk, hostile clients and signals. ctest runs the
# short sizes (label `fault`); scripts/faults runs the full sizes (WINDLOG_FAULT_FULL=1) and
# collects the FAULT-FIGURE lines every test prints.
file(GLOB fault_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src IN LISTS fault_tests)
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE windlog_store windlog_daemon_protocol
    nlohmann_json::nlohmann_json Threads::Threads GTest::gtest GTest::gtest_main
    windlog_warnings)
  target_compile_definitions(${stem} PRIVATE
    WINDLOG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" WINDLOG_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # Asio's inlined scheduler trips GCC 12's -Wnull-dereference (as in tests/CMakeLists.txt);
  # a source property comes after the target's warning flags, so it wins.
  set_property(SOURCE ${src} APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
  add_dependencies(${stem} windlogd am4204-sim)
  gtest_discover_tests(${stem} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS fault TIMEOUT 120 RUN_SERIAL TRUE)
  list(APPEND fault_targets ${stem})
endforeach()
add_custom_target(fault_tests DEPENDS ${fault_targets})
