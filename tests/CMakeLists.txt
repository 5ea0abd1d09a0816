include(GeotrackTesting)

# One suite per stage folder that has *_test.cpp files; stages without OpenCV skip its PCH.
foreach(stage core io robust tracking traffic metrics geo)
  set(GEOTRACK_PCH_OPENCV OFF)
  geotrack_add_test_suite(${stage})
endforeach()
# The exports (exports/): kepler, SUMO, LevelX, MOT always; the GDAL formats with geotrack::gis.
set(GEOTRACK_PCH_OPENCV OFF)
if(TARGET geotrack::gis)
  geotrack_add_test_suite(exports LIBS geotrack::gis)
else()
  geotrack_add_test_suite(exports)
endif()
foreach(stage features matching registration detection campaign pipeline sim wrangling)
  set(GEOTRACK_PCH_OPENCV ON)
  geotrack_add_test_suite(${stage})
endforeach()
# The command-line program's tests run the built `geotrack` executable.
if(GEOTRACK_BUILD_EXAMPLES)
  set(GEOTRACK_PCH_OPENCV ON)
  geotrack_add_test_suite(cli LIBS geotrack::app)
  if(TARGET geotrack_cli_tests)
    add_dependencies(geotrack_cli_tests geotrack_cli)
  endif()
  # Real Slurm (slurm-wlm, munge): the tests start and stop a one-machine cluster themselves
  # (tests/cluster/slurm-cluster.sh); label "cluster".
  geotrack_add_test_suite(cluster)
  if(TARGET geotrack_cluster_tests)
    add_dependencies(geotrack_cluster_tests geotrack_cli)
  endif()
  # The interactive report in a real browser (headless Chromium driven by playwright-core from npm,
  # installed by scripts/install-npm-deps): screenshots in <build>/tests/report/.
  add_test(NAME "report: the report of a synthetic flight and of the geo-trax sample in headless Chromium"
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/run_report_test.sh $<TARGET_FILE:geotrack_cli> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/report ${GEOTRACK_DATA_DIR})
  set_tests_properties("report: the report of a synthetic flight and of the geo-trax sample in headless Chromium"
    PROPERTIES LABELS report SKIP_REGULAR_EXPRESSION "GEOTRACK-SKIPPED" TIMEOUT 300 RESOURCE_LOCK chromium)
endif()

# The Python package's pytest suites (tests/python/), when the package is built.
if(TARGET geotrack_python)
  add_subdirectory(python)
endif()

option(GEOTRACK_TEST_CONSUMERS "Build the consumer projects as tests (needs a non-sanitizer build)" ON)
if(GEOTRACK_TEST_CONSUMERS AND NOT GEOTRACK_SANITIZE)
  add_test(NAME "consumers: find_package on the installed tree"
    COMMAND ${CMAKE_COMMAND} -DGEOTRACK_BUILD=${PROJECT_BINARY_DIR} -DMODE=find_package
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumers -DGENERATOR=${CMAKE_GENERATOR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/consumers/run_consumer.cmake)
  add_test(NAME "consumers: add_subdirectory"
    COMMAND ${CMAKE_COMMAND} -DGEOTRACK_BUILD=${PROJECT_BINARY_DIR} -DMODE=subdirectory
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumers -DGEOTRACK_SOURCE=${PROJECT_SOURCE_DIR}
            -DGENERATOR=${CMAKE_GENERATOR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/consumers/run_consumer.cmake)
  add_test(NAME "consumers: find_package COMPONENTS core needs only Eigen"
    COMMAND ${CMAKE_COMMAND} -DGEOTRACK_BUILD=${PROJECT_BINARY_DIR} -DMODE=core_only
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumers -DGENERATOR=${CMAKE_GENERATOR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/consumers/run_consumer.cmake)
  add_test(NAME "consumers: the standard policy sets header-only"
    COMMAND ${CMAKE_COMMAND} -DGEOTRACK_BUILD=${PROJECT_BINARY_DIR} -DMODE=header_only
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumers -DGENERATOR=${CMAKE_GENERATOR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/consumers/run_consumer.cmake)
  set(_consumers "consumers: find_package on the installed tree" "consumers: add_subdirectory"
      "consumers: find_package COMPONENTS core needs only Eigen" "consumers: the standard policy sets header-only")
  if(TARGET geotrack_instances)
    add_test(NAME "consumers: an application linking geotrack::instances"
      COMMAND ${CMAKE_COMMAND} -DGEOTRACK_BUILD=${PROJECT_BINARY_DIR} -DMODE=instances
              -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumers -DGENERATOR=${CMAKE_GENERATOR}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/consumers/run_consumer.cmake)
    list(APPEND _consumers "consumers: an application linking geotrack::instances")
  endif()
  set_tests_properties(${_consumers} PROPERTIES LABELS consumers)
endif()
