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
execute_process(COMMAND ${work}/build/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(rc OR NOT out MATCHES "geotrack consumer ok")
  message(FATAL_ERROR "the ${MODE} consumer did not run correctly (${rc}): ${out}")
endif()
