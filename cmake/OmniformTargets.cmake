# Helpers every folder uses, so that each target gets the same warnings and layout.

# omniform_library(NAME [HOT] SOURCES ... DEPS ...)
# A static library omniform_<NAME> with the public headers in include/ and
# private headers beside its sources.
function(omniform_library name)
  cmake_parse_arguments(ARG "HOT" "" "SOURCES;DEPS" ${ARGN})
  add_library(omniform_${name} STATIC ${ARG_SOURCES})
  add_library(omniform::${name} ALIAS omniform_${name})
  target_include_directories(omniform_${name}
    PUBLIC ${PROJECT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(omniform_${name} PRIVATE ${OMNIFORM_WARNINGS})
  if(ARG_HOT)
    # Per-pixel loops (renderer, segmentation) are vectorized at -O3 only:
    # the default RelWithDebInfo build (-O2 -g) would leave them 2x slower.
    target_compile_options(omniform_${name} PRIVATE $<$<CONFIG:RelWithDebInfo>:-O3>)
  endif()
  target_link_libraries(omniform_${name} PUBLIC ${ARG_DEPS})
endfunction()

# omniform_test(NAME SOURCES ... DEPS ... [LABELS ...] [TIMEOUT s])
# One GoogleTest executable registered as one ctest test.  Label "threaded"
# marks tests that belong in the ThreadSanitizer run.
function(omniform_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${OMNIFORM_WARNINGS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gmock GTest::gtest GTest::gtest_main Threads::Threads)
  add_test(NAME ${name} COMMAND ${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
  if(OMNIFORM_TSAN)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT
      "TSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/tsan.supp second_deadlock_stack=1")
  endif()
  if(OMNIFORM_ASAN)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
  endif()
endfunction()

# omniform_tool(NAME SOURCES ... DEPS ...): an executable main in build/.
function(omniform_tool name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${OMNIFORM_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endfunction()
