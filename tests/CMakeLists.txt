include(GeotrackTesting)

# The layer order of docs/architecture.md (its ```layers block) checked against every #include of
# include/geotrack/ (label "layering"; no compiler, a Python script): the tree itself, then the
# check's own self-checks, so that it cannot pass vacuously.
find_program(GEOTRACK_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(GEOTRACK_PYTHON3 NAMES python3)
if(GEOTRACK_PYTHON3)
  set(_layering ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py)
  add_test(NAME "layering: include/geotrack obeys the layer order of docs/architecture.md"
    COMMAND ${GEOTRACK_PYTHON3} ${_layering} --root ${PROJECT_SOURCE_DIR} --generated ${GEOTRACK_GENERATED_INCLUDE_DIR})
  add_test(NAME "layering: the check fails on each kind of broken tree (self-test)"
    COMMAND ${GEOTRACK_PYTHON3} ${_layering} --root ${PROJECT_SOURCE_DIR} --self-test)
  add_test(NAME "layering: the check fails on an upward edge (fixtures/upward_edge)"
    COMMAND ${GEOTRACK_PYTHON3} ${_layering} --root ${CMAKE_CURRENT_SOURCE_DIR}/layering/fixtures/upward_edge
            --expect "include/geotrack/core/bad.hpp:5: forbidden edge core (core) -> io (io), upward")
  set_tests_properties("layering: include/geotrack obeys the layer order of docs/architecture.md"
    "layering: the check fails on each kind of broken tree (self-test)"
    "layering: the check fails on an upward edge (fixtures/upward_edge)" PROPERTIES LABELS layering TIMEOUT 60)
else()
  message(STATUS "geotrack: no python3, the layering tests are not registered")
endif()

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
foreach(stage features matching registration detection campaign pipeline sim wrangling measures)
  set(GEOTRACK_PCH_OPENCV ON)
  geotrack_add_test_suite(${stage})
endforeach()
# The application layer (typed configuration, overrides, run-time choices): links geotrack::app.
set(GEOTRACK_PCH_OPENCV ON)
geotrack_add_test_suite(app LIBS geotrack::app)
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

# The uncertainty columns' coverage on one short synthetic flight, in a loose band (the full
# validation is in scripts/run-benchmarks); once per build kind, not under the sanitizers (minutes).
if(GEOTRACK_BUILD_EXAMPLES AND NOT GEOTRACK_SANITIZE AND GEOTRACK_PYTHON3)
  add_test(NAME "uncertainty: coverage of a synthetic flight stays in its band (regression guard)"
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/uncertainty/run_guard.sh $<TARGET_FILE:geotrack_cli> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/uncertainty-guard)
  set_tests_properties("uncertainty: coverage of a synthetic flight stays in its band (regression guard)"
    PROPERTIES LABELS uncertainty TIMEOUT 900)
endif()

# The API reference (docs/Doxyfile): doxygen must report no warning on the public headers; the HTML
# lands in <build>/tests/api-docs/html. Skipped when doxygen is missing; once per build kind.
if(NOT GEOTRACK_SANITIZE)
  add_test(NAME "docs: the API reference builds without doxygen warnings"
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/run_api_docs_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/api-docs)
  set_tests_properties("docs: the API reference builds without doxygen warnings"
    PROPERTIES LABELS docs SKIP_REGULAR_EXPRESSION "GEOTRACK-SKIPPED" TIMEOUT 300)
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
    if(TARGET geotrack_cli)
      add_test(NAME "consumers: an application on the library alone writes the program's extract and georeference files"
        COMMAND ${CMAKE_COMMAND} -DGEOTRACK_BUILD=${PROJECT_BINARY_DIR} -DMODE=app
                -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumers -DGENERATOR=${CMAKE_GENERATOR}
                -DGEOTRACK_EXE=$<TARGET_FILE:geotrack_cli> -DSCENE=${PROJECT_SOURCE_DIR}/examples/data/00003.jpg
                -P ${CMAKE_CURRENT_SOURCE_DIR}/consumers/run_consumer.cmake)
      list(APPEND _consumers "consumers: an application on the library alone writes the program's extract and georeference files")
    endif()
  endif()
  if(GEOTRACK_PYTHON3)  # find_package(geotrack COMPONENTS c) finds every library c's headers include
    add_test(NAME "consumers: each component declares what its headers include"
      COMMAND ${GEOTRACK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/consumers/components.py --build ${PROJECT_BINARY_DIR}
              --generator ${CMAKE_GENERATOR})
    list(APPEND _consumers "consumers: each component declares what its headers include")
  endif()
  set_tests_properties(${_consumers} PROPERTIES LABELS consumers)
endif()
