# Integration tests (issue #5): real processes on loopback (am4204-sim -> windlogd -> database
# -> WebSocket stream). Each *_test.cpp is one executable; harness.hpp starts and bounds the
# processes. They run the built binaries, so they depend on them.
windlog_add_tests(DEPS windlog_daemon windlog_store windlog_wind windlog_daemon_protocol
  nlohmann_json::nlohmann_json Threads::Threads)
foreach(t daemon_ingest_test daemon_stream_test daemon_psd_test daemon_auth_test)
  if(TARGET ${t})
    add_dependencies(${t} windlogd am4204-sim windlog)
    get_target_property(sources ${t} SOURCES)
    set_property(SOURCE ${sources} APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
  endif()
endforeach()
# The fault suite (issue #8): label `fault`, short sizes under ctest, full with scripts/faults.
add_subdirectory(fault)
