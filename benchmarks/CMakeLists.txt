# One Google Benchmark executable per benchmarks/<stage>/*_bench.cpp file.
find_package(benchmark REQUIRED)
file(GLOB_RECURSE bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
add_custom_target(geotrack_benchmarks)  # every benchmark executable (scripts/run-benchmarks --smoke)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(geotrack_${name} ${src})
  add_dependencies(geotrack_benchmarks geotrack_${name})
  target_link_libraries(geotrack_${name} PRIVATE geotrack::geotrack ${GEOTRACK_INSTANCES_TARGET} geotrack_dev_flags benchmark::benchmark)
  target_include_directories(geotrack_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(geotrack_${name} PRIVATE GEOTRACK_DATA_DIR="${GEOTRACK_DATA_DIR}"
    GEOTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(name STREQUAL "detector_first_bench")  # a whole extract: the application layer
    target_link_libraries(geotrack_${name} PRIVATE geotrack::app)
  endif()
  if(name STREQUAL "exports_bench" AND TARGET geotrack::gis)
    target_link_libraries(geotrack_${name} PRIVATE geotrack::gis)
  endif()
endforeach()
