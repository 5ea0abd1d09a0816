cmake_minimum_required(VERSION 3.25)

file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/geotrack/version.hpp" _geotrack_version_hpp)
string(REGEX MATCH "GEOTRACK_VERSION_STRING \"([0-9]+\\.[0-9]+\\.[0-9]+)\"" _ "${_geotrack_version_hpp}")
project(geotrack VERSION ${CMAKE_MATCH_1} LANGUAGES CXX
        DESCRIPTION "Georeferenced vehicle trajectories from drone video (header-only C++20)")

set(GEOTRACK_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(GEOTRACK_TOP_LEVEL ON)
endif()

option(GEOTRACK_BUILD_TESTS "Build the doctest suites" ${GEOTRACK_TOP_LEVEL})
option(GEOTRACK_BUILD_EXAMPLES "Build the geotrack command-line program" ${GEOTRACK_TOP_LEVEL})
option(GEOTRACK_BUILD_BENCHMARKS "Build the Google Benchmark executables" OFF)
option(GEOTRACK_SANITIZE "Build tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GEOTRACK_BUILD_FUZZERS "Build the libFuzzer harnesses and their replay tests (needs clang)" OFF)
set(GEOTRACK_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the real third-party test data (tests skip when it is absent)")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(GeotrackTargets)

if(GEOTRACK_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

if(GEOTRACK_BUILD_TESTS OR GEOTRACK_BUILD_EXAMPLES OR GEOTRACK_BUILD_BENCHMARKS OR GEOTRACK_BUILD_FUZZERS)
  include(GeotrackDevFlags)
  if(TARGET geotrack_instances)
    target_link_libraries(geotrack_instances PRIVATE $<BUILD_INTERFACE:geotrack_dev_flags>)
  endif()
endif()
# The project's own programs and tests link the compiled instances when they are built (the
# sanitizer build leaves them off, so the header-only path is tested too).
set(GEOTRACK_INSTANCES_TARGET "")
if(TARGET geotrack_instances)
  set(GEOTRACK_INSTANCES_TARGET geotrack::instances)
endif()
if(GEOTRACK_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
include(GeotrackPython)
if(GEOTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEOTRACK_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(GEOTRACK_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

include(GeotrackInstall)
