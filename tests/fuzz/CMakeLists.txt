# libFuzzer harnesses of every reader (docs/security.md), built with clang only
# (-fsanitize=fuzzer,address,undefined). Each harness is one executable geotrack_fuzz_<name>; its
# ctest test "fuzz: replay <name>" runs it over the committed seed corpus (corpus/<name>/), the
# regression inputs of past findings (regressions/<name>/) and the real files of the shared data
# folder named by SEEDS, without fuzzing. scripts/run-fuzz fuzzes them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GEOTRACK_BUILD_FUZZERS needs clang (libFuzzer): configure with CMAKE_CXX_COMPILER=clang++-14")
endif()
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(pugixml REQUIRED)

set(GEOTRACK_FUZZ_SANITIZERS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
set(GEOTRACK_FUZZ_LIST "")

# geotrack_add_fuzzer(<name> [LIBS <targets...>] [SEEDS <globs relative to GEOTRACK_DATA_DIR>...])
function(geotrack_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS;SEEDS" ${ARGN})
  set(target geotrack_fuzz_${name})
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cpp)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  target_compile_options(${target} PRIVATE ${GEOTRACK_FUZZ_SANITIZERS} -fno-omit-frame-pointer
    -Wall -Wextra -Werror -Wno-missing-field-initializers -Wno-deprecated-enum-enum-conversion)
  target_compile_definitions(${target} PRIVATE GEOTRACK_ENABLE_ASSERTS)
  target_link_options(${target} PRIVATE ${GEOTRACK_FUZZ_SANITIZERS})
  target_link_libraries(${target} PRIVATE geotrack::core ${ARG_LIBS})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/examples/geotrack)
  set(dict "")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dict/${name}.dict)
    set(dict ${CMAKE_CURRENT_SOURCE_DIR}/dict/${name}.dict)
  endif()
  add_test(NAME "fuzz: replay ${name}"
    COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:${target}> -DNAME=${name} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
            -DDATA=${GEOTRACK_DATA_DIR} "-DSEEDS=${ARG_SEEDS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/replay.cmake)
  # Leak checks on (the ASan build of scripts/run-tests turns them off for its own tests).
  set_tests_properties("fuzz: replay ${name}" PROPERTIES LABELS fuzz SKIP_REGULAR_EXPRESSION "GEOTRACK-SKIPPED"
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  string(REPLACE ";" "," seeds_csv "${ARG_SEEDS}")
  set_property(GLOBAL APPEND_STRING PROPERTY GEOTRACK_FUZZ_LIST "${name}\t$<TARGET_FILE:${target}>\t${dict}\t${seeds_csv}\n")
endfunction()

set(J nlohmann_json::nlohmann_json)
set(Y yaml-cpp)
# The program's configuration loader (pipeline_config.hpp) resolves preset names (-c NAME).
set(P geotrack::app)
# Library readers (include/geotrack/io, wrangling, campaign, geo, metrics).
geotrack_add_fuzzer(numbers)
geotrack_add_fuzzer(tracks SEEDS geotrax-U/results-full/U_video_cut.txt)
geotrack_add_fuzzer(vid_transf SEEDS geotrax-U/results-full/U_video_cut_vid_transf.txt)
geotrack_add_fuzzer(geo_transf SEEDS geotrax-U/results-full/U_video_cut_geo_transf.txt)
geotrack_add_fuzzer(ortho_params LIBS geotrack::geo SEEDS geotrax-U/U_ortho_affine_refit.txt)
geotrack_add_fuzzer(dataset_csv SEEDS geotrax-U/results-full/U_video_cut.csv geodesy/test_vectors_epsg5186.csv)
geotrack_add_fuzzer(flight_log SEEDS geotrax-U/U_video_cut_flightlog.csv)
geotrack_add_fuzzer(dji_srt SEEDS dji-srt/*.srt)
geotrack_add_fuzzer(timestamp)
geotrack_add_fuzzer(mot SEEDS tud-motmetrics/*/*.txt tud-motmetrics/*/det/det.txt pets2009-s2l1/*.txt
                    tracker-golden-synth/det.txt tracker-golden-synth/gt.txt tracker-golden-synth/trk_*.txt)
geotrack_add_fuzzer(warps SEEDS tracker-golden-synth/*warps*.txt)
geotrack_add_fuzzer(yolo SEEDS songdo-scenes/*.txt)
geotrack_add_fuzzer(voc LIBS pugixml::pugixml)
geotrack_add_fuzzer(coco LIBS ${J})
geotrack_add_fuzzer(segmentation)
geotrack_add_fuzzer(gates LIBS ${J})
geotrack_add_fuzzer(cut_list LIBS geotrack::media geotrack::geo)
geotrack_add_fuzzer(aggregate SEEDS geotrax-U/results-full/U_video_cut.csv)
geotrack_add_fuzzer(geotiff LIBS geotrack::geo SEEDS geodesy/geomatrix.tif)
geotrack_add_fuzzer(gcps)
geotrack_add_fuzzer(campaign_spec LIBS ${J} SEEDS stabilo-optimize-results/*_benchmark.json)
geotrack_add_fuzzer(campaign_results LIBS ${J} geotrack::vision SEEDS stabilo-optimize-results/*.json)
geotrack_add_fuzzer(georeference LIBS geotrack::geo SEEDS geotrax-U/results-full/U_video_cut.txt)
geotrack_add_fuzzer(trackers)
geotrack_add_fuzzer(replay LIBS geotrack::vision SEEDS tracker-golden-synth/det.txt geotrax-U/results-full/U_video_cut.txt)
geotrack_add_fuzzer(option_values LIBS geotrack::geotrack ${P})
# The geotrack program's own readers (examples/geotrack).
geotrack_add_fuzzer(yaml_config LIBS geotrack::geotrack ${Y} ${P} SEEDS geotrax-U/geotrax_default.yaml geotrax-presets/*.yaml)
geotrack_add_fuzzer(cli_files LIBS geotrack::geotrack ${Y} ${P} SEEDS geotrax-presets/*.yaml)
geotrack_add_fuzzer(location_map LIBS geotrack::geotrack ${J} ${P} SEEDS dji-srt/songdo_intersections.json)
geotrack_add_fuzzer(homography_any LIBS geotrack::geotrack ${J} ${Y} ${P})

# The list scripts/run-fuzz reads: name, binary, dictionary, shared seeds (tab-separated).
get_property(list GLOBAL PROPERTY GEOTRACK_FUZZ_LIST)
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/fuzz/fuzzers.tsv CONTENT "# data=${GEOTRACK_DATA_DIR}\n${list}")
