# One doctest executable per stage, registered through one helper (STYLE.md, "Tests").
find_package(doctest REQUIRED)
include(doctest)

add_library(geotrack_test_main OBJECT ${PROJECT_SOURCE_DIR}/tests/support/test_main.cpp)
target_link_libraries(geotrack_test_main PUBLIC doctest::doctest geotrack_dev_flags)

# geotrack_add_test_suite(<stage> [LIBS <targets...>])
# Builds geotrack_<stage>_tests from tests/<stage>/*_test.cpp; each TEST_CASE becomes one ctest
# test labelled <stage>. A test that prints "GEOTRACK-SKIPPED" (missing real data) is reported
# as skipped, not passed.
function(geotrack_add_test_suite stage)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  foreach(src ${sources})
    # doctest's --test-case filter splits on ',' and CMake lists on ';': a name with either would
    # silently run nothing, so refuse it at configure time.
    file(STRINGS ${src} bad REGEX "TEST_CASE(_TEMPLATE)?\\(\"[^\"]*[,;]")
    if(bad)
      message(FATAL_ERROR "${src}: a TEST_CASE name contains ',' or ';': ${bad}")
    endif()
  endforeach()
  set(target geotrack_${stage}_tests)
  add_executable(${target} ${sources} $<TARGET_OBJECTS:geotrack_test_main>)
  target_link_libraries(${target} PRIVATE geotrack::geotrack geotrack_dev_flags doctest::doctest ${ARG_LIBS})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${target} PRIVATE
    GEOTRACK_DATA_DIR="${GEOTRACK_DATA_DIR}"
    GEOTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GEOTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(pch <doctest/doctest.h> <Eigen/Core> <Eigen/Dense> <vector> <string> <filesystem>)
  if(GEOTRACK_PCH_OPENCV)
    list(APPEND pch <opencv2/core.hpp> <opencv2/imgproc.hpp> <opencv2/features2d.hpp>)
  endif()
  target_precompile_headers(${target} PRIVATE ${pch})
  doctest_discover_tests(${target}
    TEST_PREFIX "${stage}: "
    PROPERTIES LABELS ${stage} SKIP_REGULAR_EXPRESSION "GEOTRACK-SKIPPED"
    ENVIRONMENT "GEOTRACK_BINARY_DIR=${PROJECT_BINARY_DIR}")
endfunction()
