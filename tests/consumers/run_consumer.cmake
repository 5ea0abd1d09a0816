# Builds and runs one consumer project in a scratch folder. MODE = find_package (everything),
# core_only (COMPONENTS core, the other dependencies unfindable), instances (the compiled
# policies), header_only (the same program without them) - all on the installed tree - or
# subdirectory (add_subdirectory of the source).
set(work ${GEOTRACK_BUILD}/consumer-${MODE})
file(REMOVE_RECURSE ${work})
if(NOT MODE STREQUAL "subdirectory")
  execute_process(COMMAND ${CMAKE_COMMAND} --install ${GEOTRACK_BUILD} --prefix ${work}/prefix
                  RESULT_VARIABLE rc OUTPUT_QUIET)
  if(rc)
    message(FATAL_ERROR "cmake --install failed (${rc})")
  endif()
  set(args -DCMAKE_PREFIX_PATH=${work}/prefix)
  set(src ${SOURCE}/${MODE})
else()
  set(args -DGEOTRACK_SOURCE=${GEOTRACK_SOURCE})
  set(src ${SOURCE}/subdirectory)
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${src} -B ${work}/build -G ${GENERATOR} ${args}
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the ${MODE} consumer failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${work}/build RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the ${MODE} consumer failed (${rc})")
endif()
set(run_args "")
if(MODE STREQUAL "app")
  # A 1-second synthetic flight; the program's extract and the consumer's must write the same bytes.
  set(flight ${work}/flight)
  execute_process(COMMAND ${GEOTRACK_EXE} -q synth --scene ${SCENE} --out ${flight} --seconds 1 --size 960x540
                          --seed 3 RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "geotrack synth failed (${rc})")
  endif()
  execute_process(COMMAND ${GEOTRACK_EXE} -q extract ${flight}/video.mp4 --detections ${flight}/detections
                          --detections-format yolo -o ${work}/program RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "geotrack extract failed (${rc})")
  endif()
  execute_process(COMMAND ${GEOTRACK_EXE} -q georeference ${work}/program/video.txt
                          --vid-transf ${work}/program/video_vid_transf.txt --geo-transf ${flight}/geo_transf.txt
                          --ortho-params ${flight}/ortho_affine.txt --segmentation ${flight}/segmentation.csv
                          --frame-size 960x540 --fps 29.97002997 -o ${work}/program/video.csv RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "geotrack georeference failed (${rc})")
  endif()
  set(run_args ${flight} ${work}/library)
endif()
execute_process(COMMAND ${work}/build/consumer ${run_args} RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(rc OR NOT out MATCHES "geotrack consumer ok")
  message(FATAL_ERROR "the ${MODE} consumer did not run correctly (${rc}): ${out}")
endif()
if(MODE STREQUAL "app")
  foreach(f video.txt video_vid_transf.txt video_registration.csv video_reg_sigma.txt video.csv)
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${work}/program/${f} ${work}/library/${f}
                    RESULT_VARIABLE rc)
    if(rc)
      message(FATAL_ERROR "the consumer's ${f} differs from the program's (${work}/program, ${work}/library)")
    endif()
  endforeach()
  message(STATUS "the consumer wrote the program's bytes")
endif()
