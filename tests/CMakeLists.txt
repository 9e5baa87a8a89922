find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# evalrun_test(NAME [E2E] SOURCES ... DEPS ...): one GoogleTest binary registered test by test,
# labelled "unit" (ctest -L unit: the fast library tests) or, with E2E, "e2e" (tests that run
# the evalrun binary or whole experiments).
function(evalrun_test name)
  cmake_parse_arguments(ARG "E2E" "" "SOURCES;DEPS" ${ARGN})
  if(ARG_E2E)
    set(label e2e)
  else()
    set(label unit)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${EVALRUN_WARNINGS})
  target_compile_definitions(${name} PRIVATE EVALRUN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             EVALRUN_BINARY_DIR="${CMAKE_BINARY_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  if(label STREQUAL "unit")
    set_property(GLOBAL APPEND PROPERTY EVALRUN_UNIT_TESTS ${name})
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} PROPERTIES TIMEOUT 300
                       LABELS ${label})
endfunction()

# evalrun_benchmark(NAME SOURCES ... DEPS ...): Google Benchmark binaries; built, not run by ctest.
function(evalrun_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/bench/bench_main.cc)
  target_compile_options(${name} PRIVATE ${EVALRUN_WARNINGS})
  target_compile_definitions(${name} PRIVATE EVALRUN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} evalrun_util benchmark::benchmark)
endfunction()

# All of them by default; the sanitizer build (EVALRUN_FUZZ) sets its own list.
if(NOT DEFINED EVALRUN_TEST_FOLDERS)
  set(EVALRUN_TEST_FOLDERS util geometry config dataset render perturb preprocess descriptors
                           match pose metrics stats runner report cli integration bench)
endif()
foreach(folder ${EVALRUN_TEST_FOLDERS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
