# Shared build settings for every windlogd target.

# Warnings (and -Werror in CI) for our own code only, never for third-party headers.
add_library(windlog_warnings INTERFACE)
target_compile_options(windlog_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(WINDLOG_WERROR)
  target_compile_options(windlog_warnings INTERFACE -Werror)
endif()

if(WINDLOG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12's -Wmaybe-uninitialized is unreliable under the sanitizers' instrumentation (false
  # positives inside Boost.Beast's buffers); the Release build keeps the warning as an error.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(windlog_warnings INTERFACE -Wno-maybe-uninitialized)
  endif()
endif()

# ThreadSanitizer (tsan preset): cannot be combined with ASan in one build.
if(WINDLOG_SANITIZE_THREAD)
  if(WINDLOG_SANITIZE OR WINDLOG_FUZZ)
    message(FATAL_ERROR "WINDLOG_SANITIZE_THREAD excludes WINDLOG_SANITIZE and WINDLOG_FUZZ")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC's -Wtsan fires on the std::atomic_thread_fence in Boost.Asio's std_fenced_block (TSan
    # does not model fences). Asio hands handlers over under its scheduler's mutex, which TSan
    # does see; the fences are extra ordering, so the warning is not about our code.
    target_compile_options(windlog_warnings INTERFACE -Wno-tsan)
  endif()
endif()

# TSan and GCC's target_clones do not mix: a clone's ifunc resolver runs while the dynamic
# loader relocates, before the TSan runtime is up, and crashes in its instrumentation. Sources
# using target_clones (SIMD numeric kernels, one instance per thread, no shared state) are
# compiled without TSan; the threads' hand-offs are in other, instrumented files. Called at the
# end of the top-level CMakeLists.txt, once every module directory is known.
function(windlog_tsan_skip_ifunc_sources)
  if(NOT WINDLOG_SANITIZE_THREAD)
    return()
  endif()
  foreach(dir common wind drivers schema daemon cli)
    file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.cpp)
    # Re-run this scan when a source changes (it may gain or lose target_clones).
    set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
      ${sources})
    foreach(src IN LISTS sources)
      file(STRINGS ${src} clones REGEX "target_clones")
      if(clones)
        get_filename_component(src_dir ${src} DIRECTORY)
        set_property(SOURCE ${src} DIRECTORY ${src_dir} APPEND PROPERTY COMPILE_OPTIONS
          -fno-sanitize=thread)
        message(STATUS "TSan: not instrumenting ${src} (target_clones)")
      endif()
    endforeach()
  endforeach()
endfunction()

# libFuzzer (fuzz preset, fuzz/): every library gets coverage instrumentation plus ASan+UBSan;
# only the fuzz executables link the libFuzzer driver (-fsanitize=fuzzer in fuzz/).
if(WINDLOG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WINDLOG_FUZZ needs clang (cmake --preset fuzz uses clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# windlog_module(NAME [SOURCES...] DEPS ...): a static library for one module. Sources default
# to every *.cpp in the current folder that is not a test (*_test.cpp) or a main (*_main.cpp).
function(windlog_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_SOURCES)
    file(GLOB ARG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
    list(FILTER ARG_SOURCES EXCLUDE REGEX "(_test|_main)\\.cpp$")
  endif()
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE windlog_warnings)
endfunction()

# windlog_add_tests(DEPS ...): one GoogleTest executable per *_test.cpp in the current folder;
# each TEST is registered with ctest under its own name (discovered before the tests run).
function(windlog_add_tests)
  if(NOT WINDLOG_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  foreach(src IN LISTS tests)
    get_filename_component(stem ${src} NAME_WE)
    add_executable(${stem} ${src})
    target_link_libraries(${stem} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main
      windlog_warnings)
    target_compile_definitions(${stem} PRIVATE
      WINDLOG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" WINDLOG_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(${stem} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
      PROPERTIES TIMEOUT 300)
  endforeach()
endfunction()
