cmake_minimum_required(VERSION 3.20)
# C is enabled because PCL's VTK config asks for MPI_C (see ../shared/BUILD-NOTES.md).
project(evalrun VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(EVALRUN_BUILD_TESTS "Build the unit tests and benchmarks" ON)
# scripts/fuzz: a separate build (build-fuzz/) of the libFuzzer targets, everything in it
# compiled with AddressSanitizer and UndefinedBehaviorSanitizer.
option(EVALRUN_FUZZ "Build the libFuzzer targets of tests/fuzz instead of the tests (clang)" OFF)
if(EVALRUN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EVALRUN_FUZZ needs clang (configure with CXX=clang++ CC=clang)")
  endif()
  set(EVALRUN_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                         -fno-omit-frame-pointer)
  add_compile_options(${EVALRUN_SANITIZERS} -fsanitize=fuzzer-no-link)
  add_link_options(${EVALRUN_SANITIZERS})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PCL 1.13 REQUIRED COMPONENTS common io features filters search kdtree surface)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

# Warnings for our own code only; third-party headers come in as SYSTEM.
set(EVALRUN_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-unused-parameter)

execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE EVALRUN_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT EVALRUN_GIT_REVISION)
  set(EVALRUN_GIT_REVISION unknown)
endif()

# evalrun_library(NAME SOURCES ... DEPS ...): one static library per src/ folder.
function(evalrun_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(evalrun_${name} STATIC ${ARG_SOURCES})
  target_include_directories(evalrun_${name} PUBLIC ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(evalrun_${name} PRIVATE ${EVALRUN_WARNINGS})
  target_link_libraries(evalrun_${name} PUBLIC ${ARG_DEPS})
endfunction()

add_subdirectory(src)

if(EVALRUN_FUZZ)
  add_subdirectory(tests/fuzz)
  # The unit tests of the libraries that read user input, under the same sanitizers (the
  # sanitizer stage runs them too): the instrumented libraries are built for the targets anyway.
  enable_testing()
  set(EVALRUN_TEST_FOLDERS util geometry config dataset)
  add_subdirectory(tests)
  # What scripts/fuzz builds: these tests and the fuzz targets, not the rest of src/.
  get_property(unit_tests GLOBAL PROPERTY EVALRUN_UNIT_TESTS)
  add_custom_target(sanitized_unit_tests DEPENDS ${unit_tests})
elseif(EVALRUN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
