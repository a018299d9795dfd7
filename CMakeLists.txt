cmake_minimum_required(VERSION 3.25)
project(palpa VERSION 0.1.0 DESCRIPTION "Tactile exploration daemon for a KUKA iiwa + WSG 50 cell" LANGUAGES C CXX)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")

option(PALPA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PALPA_BUILD_BENCH "Build the benchmarks in tools/bench" ON)
option(PALPA_BUILD_FUZZ "Build the libFuzzer targets (clang only)" OFF)
option(PALPA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PALPA_TSAN "Build with ThreadSanitizer (the tsan preset; not with PALPA_SANITIZE)" OFF)
option(PALPA_WERROR "Treat warnings as errors" ON)
option(PALPA_FUZZ_ONLY "Configure only what the fuzzers need (the clang fuzz preset)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(PalpaOptions)     # interface targets carrying flags: palpa_warnings, palpa_sanitizers
include(PalpaDependencies)
include(PalpaTesting)     # palpa_add_gtest, palpa_add_fuzzer, palpa_add_bench
include(PalpaComponents)   # palpa_add_component

add_subdirectory(common)
add_subdirectory(robot)
add_subdirectory(estimation)
add_subdirectory(drivers)
add_subdirectory(capture)
if(NOT PALPA_FUZZ_ONLY)
  add_subdirectory(config)
  add_subdirectory(store)
  add_subdirectory(daemon)
  add_subdirectory(tools)
endif()
include(Packaging)       # install() rules and the Debian package (CPack DEB)
if(PALPA_BUILD_TESTS OR PALPA_BUILD_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()
