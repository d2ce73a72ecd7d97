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
  target_compile_options(windlog_warnings INTERFACE -Wno-maybe-uninitialized)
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
