# The installed package: one export set per component, so that `find_package(geotrack
# COMPONENTS core)` needs only Eigen (cmake/geotrackConfig.cmake.in finds each requested
# component's dependencies, then includes its targets).
include(CMakePackageConfigHelpers)
install(DIRECTORY include/geotrack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${GEOTRACK_GENERATED_INCLUDE_DIR}/geotrack/app/preset_texts.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/geotrack/app)
install(FILES ${GEOTRACK_GENERATED_INCLUDE_DIR}/geotrack/report/asset_texts.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/geotrack/report)
set(GEOTRACK_COMPONENTS core vision geo media geotrack report app)
if(TARGET geotrack_instances)
  list(APPEND GEOTRACK_COMPONENTS instances)
endif()
if(GEOTRACK_HAVE_GIS)
  list(APPEND GEOTRACK_COMPONENTS gis)
endif()
if(GEOTRACK_HAVE_XLSX)
  list(APPEND GEOTRACK_COMPONENTS xlsx)
endif()
foreach(c ${GEOTRACK_COMPONENTS})
  install(TARGETS geotrack_${c} EXPORT geotrack-${c}-targets)
  install(EXPORT geotrack-${c}-targets NAMESPACE geotrack:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geotrack)
endforeach()
configure_package_config_file(cmake/geotrackConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/geotrackConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geotrack)
# Header-only unless the compiled instances are installed too.
if(TARGET geotrack_instances)
  set(_geotrack_arch "")
else()
  set(_geotrack_arch ARCH_INDEPENDENT)
endif()
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/geotrackConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion ${_geotrack_arch})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/geotrackConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/geotrackConfigVersion.cmake
              cmake/GeotrackFindGeographicLib.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/geotrack)
