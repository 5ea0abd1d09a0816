include(GeotrackTesting)

# One suite per stage folder that has *_test.cpp files; stages without OpenCV skip its PCH.
foreach(stage core io robust tracking traffic metrics geo)
  set(GEOTRACK_PCH_OPENCV OFF)
  geotrack_add_test_suite(${stage})
endforeach()
foreach(stage features matching registration detection campaign pipeline sim wrangling)
  set(GEOTRACK_PCH_OPENCV ON)
  geotrack_add_test_suite(${stage})
endforeach()
# The command-line program's tests run the built `geotrack` executable.
if(GEOTRACK_BUILD_EXAMPLES)
  set(GEOTRACK_PCH_OPENCV ON)
  geotrack_add_test_suite(cli)
  if(TARGET geotrack_cli_tests)
    add_dependencies(geotrack_cli_tests geotrack_cli)
  endif()
  # Real Slurm (slurm-wlm, munge): the tests start and stop a one-machine cluster themselves
  # (tests/cluster/slurm-cluster.sh); label "cluster".
  geotrack_add_test_suite(cluster)
  if(TARGET geotrack_cluster_tests)
    add_dependencies(geotrack_cluster_tests geotrack_cli)
  endif()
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
  set(_consumers "consumers: find_package on the installed tree" "consumers: add_subdirectory"
      "consumers: find_package COMPONENTS core needs only Eigen")
  if(TARGET geotrack_instances)
    add_test(NAME "consumers: an application linking geotrack::instances"
      COMMAND ${CMAKE_COMMAND} -DGEOTRACK_BUILD=${PROJECT_BINARY_DIR} -DMODE=instances
              -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumers -DGENERATOR=${CMAKE_GENERATOR}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/consumers/run_consumer.cmake)
    list(APPEND _consumers "consumers: an application linking geotrack::instances")
  endif()
  set_tests_properties(${_consumers} PROPERTIES LABELS consumers)
endif()
