# Shared build settings for every windlogd target.

# Build speed (docs/performance.md, "The test command's time"). Neither option changes what is
# built, only how fast: ccache reuses compiles across build trees and clean clones, and mold
# links the large test executables several times faster than GNU ld.
option(WINDLOG_CCACHE "Compile through ccache when it is installed" ON)
set(WINDLOG_LINKER "auto" CACHE STRING
  "Linker: auto (mold, then lld, if the compiler takes it), mold, lld or system")
set_property(CACHE WINDLOG_LINKER PROPERTY STRINGS auto mold lld system)
if(WINDLOG_CCACHE)
  find_program(WINDLOG_CCACHE_PROGRAM ccache)
  if(WINDLOG_CCACHE_PROGRAM)
    # A clone in another folder hits the same cache entries: ccache rewrites paths under the
    # checkout to relative ones, and the debug info names the build folder relative to it.
    # (The only absolute paths left on command lines are in tests/paths.cpp and windlogd's
    # main, which are small.)
    # CCACHE_NOHASHDIR: the build folder is not hashed either, so that build trees with the
    # same flags (the asan and fuzz presets' libraries) share objects; their line tables name
    # sources relative to the checkout, not to the build folder.
    set(launcher env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
      ${WINDLOG_CCACHE_PROGRAM})
    set(CMAKE_C_COMPILER_LAUNCHER ${launcher})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${launcher})
    add_compile_options(-fdebug-prefix-map=${PROJECT_SOURCE_DIR}=.)
  endif()
endif()
include(CheckLinkerFlag)
if(WINDLOG_LINKER STREQUAL "auto")
  set(linker_candidates mold lld)
elseif(WINDLOG_LINKER STREQUAL "system")
  set(linker_candidates)
else()
  set(linker_candidates ${WINDLOG_LINKER})
endif()
set(WINDLOG_LINKER_USED "system")
foreach(linker IN LISTS linker_candidates)
  check_linker_flag(CXX -fuse-ld=${linker} WINDLOG_HAVE_LD_${linker})
  if(WINDLOG_HAVE_LD_${linker})
    add_link_options(-fuse-ld=${linker})
    set(WINDLOG_LINKER_USED ${linker})
    break()
  elseif(NOT WINDLOG_LINKER STREQUAL "auto")
    message(FATAL_ERROR
      "WINDLOG_LINKER=${WINDLOG_LINKER}: ${CMAKE_CXX_COMPILER} cannot link with -fuse-ld=${linker}")
  endif()
endforeach()
message(STATUS "windlog: linker ${WINDLOG_LINKER_USED}; compiler launcher: "
  "${CMAKE_CXX_COMPILER_LAUNCHER}")

# Warnings (and -Werror in CI) for our own code only, never for third-party headers.
add_library(windlog_warnings INTERFACE)
target_compile_options(windlog_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wcast-align -Wunused -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
# -Wnull-dereference for clang only. Clang checks it in the front end, on the code as written.
# GCC checks it after inlining and optimisation, and at -O3 it reports paths inside Boost's
# headers (Asio's scheduler, program_options' strings) that cannot be taken, in every file that
# includes them; which files that is changes with what gets inlined.
target_compile_options(windlog_warnings INTERFACE
  $<$<CXX_COMPILER_ID:Clang>:-Wnull-dereference>)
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
  foreach(dir common wind drivers store protocol daemon cli sim)
    file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.cpp)
    # Re-run this scan when a source changes (it may gain or lose target_clones).
    set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
      ${sources})
    foreach(src IN LISTS sources)
      file(STRINGS ${src} clones REGEX "target_clones|WINDLOG_TARGET_CLONES")
      if(clones)
        get_filename_component(src_dir ${src} DIRECTORY)
        set_property(SOURCE ${src} DIRECTORY ${src_dir} APPEND PROPERTY COMPILE_OPTIONS
          -fno-sanitize=thread)
        message(STATUS "TSan: not instrumenting ${src} (target_clones)")
      endif()
    endforeach()
  endforeach()
endfunction()

# libFuzzer (fuzz preset, fuzz/): every library gets ASan+UBSan with exactly the asan preset's
# flags, so that ccache serves the libraries the fuzzers only link (wind/, for the config
# parser's checks) from the ASan build's objects. Coverage instrumentation (fuzzer-no-link) goes
# only on the libraries whose parsers are fuzzed, in fuzz/; only the fuzz executables link the
# libFuzzer driver (-fsanitize=fuzzer).
if(WINDLOG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WINDLOG_FUZZ needs clang (cmake --preset fuzz uses clang++-14)")
  endif()
  if(WINDLOG_SANITIZE)
    message(FATAL_ERROR "WINDLOG_FUZZ already builds with ASan+UBSan; leave WINDLOG_SANITIZE off")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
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

# windlog_add_tests(NAME exe DEPS ... [LABELS ...] [TIMEOUT s] [RUN_SERIAL]): one GoogleTest
# executable for the current folder, built from every *_test.cpp in it. One executable per
# module rather than per file: each links the heavy libraries once, and a sanitizer build spends
# much of its time linking. Each TEST is still its own ctest entry, run in its own process
# (gtest_discover_tests, discovered before the tests run), with the given properties.
function(windlog_add_tests)
  if(NOT WINDLOG_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "RUN_SERIAL" "NAME;TIMEOUT" "DEPS;LABELS" ${ARGN})
  if(NOT ARG_NAME)
    message(FATAL_ERROR "windlog_add_tests needs NAME (in ${CMAKE_CURRENT_SOURCE_DIR})")
  endif()
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  if(NOT tests)
    message(FATAL_ERROR "windlog_add_tests: no *_test.cpp in ${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${ARG_NAME} ${tests})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} windlog_test_paths GTest::gtest
    GTest::gtest_main windlog_warnings)
  set(props TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    list(APPEND props LABELS "${ARG_LABELS}")
  endif()
  if(ARG_RUN_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${ARG_NAME} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES ${props})
endfunction()
