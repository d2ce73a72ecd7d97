# libFuzzer targets, built only by the fuzz preset (WINDLOG_FUZZ, clang). Each
# fuzz_<name>.cpp is one executable fuzz_<name>, seeded from corpus/<name>/ and, when present,
# using the dictionary <name>.dict; scripts/fuzz builds and runs them.
set(fuzz_targets
  lutron_lexer:windlog_lutron
  lutron_decoder:windlog_lutron
  client_message:windlog_protocol
  sample_csv:windlog_store
  config:windlog_daemon_config
  mqtt_payload:windlog_mqtt)

# Coverage feedback from the code under test: each fuzzed library and the common helpers its
# parsers call. The rest (wind/, Beast's headers) is built exactly as in the asan preset.
foreach(lib windlog_common windlog_lutron windlog_protocol windlog_store windlog_daemon_config
    windlog_mqtt)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

add_custom_target(windlog_fuzz)
foreach(entry IN LISTS fuzz_targets)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${lib} windlog_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer-no-link)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(windlog_fuzz fuzz_${name})
endforeach()
