# INTERFACE targets per dependency group (architecture.md, "Dependency rule").
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d flann calib3d video videoio dnn)
include(GeotrackFindGeographicLib)

add_library(geotrack_core INTERFACE)
add_library(geotrack::core ALIAS geotrack_core)
set_target_properties(geotrack_core PROPERTIES EXPORT_NAME core)
target_compile_features(geotrack_core INTERFACE cxx_std_20)
target_include_directories(geotrack_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(geotrack_core INTERFACE Eigen3::Eigen)

add_library(geotrack_vision INTERFACE)
add_library(geotrack::vision ALIAS geotrack_vision)
set_target_properties(geotrack_vision PROPERTIES EXPORT_NAME vision)
target_link_libraries(geotrack_vision INTERFACE geotrack_core ${OpenCV_LIBS})

add_library(geotrack_geo INTERFACE)
add_library(geotrack::geo ALIAS geotrack_geo)
set_target_properties(geotrack_geo PROPERTIES EXPORT_NAME geo)
target_link_libraries(geotrack_geo INTERFACE geotrack_core GeographicLib::GeographicLib)

# FFmpeg's libraries for lossless remuxing (wrangling/remux.hpp) and for decoding with damage
# detection and exact seeking (pipeline/ffmpeg_source.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GEOTRACK_LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
add_library(geotrack_media INTERFACE)
add_library(geotrack::media ALIAS geotrack_media)
set_target_properties(geotrack_media PROPERTIES EXPORT_NAME media)
target_link_libraries(geotrack_media INTERFACE geotrack_core PkgConfig::GEOTRACK_LIBAV)

# pugixml for the Pascal VOC reader (io/voc.hpp).
find_package(pugixml REQUIRED)

add_library(geotrack_geotrack INTERFACE)
add_library(geotrack::geotrack ALIAS geotrack_geotrack)
set_target_properties(geotrack_geotrack PROPERTIES EXPORT_NAME geotrack)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(geotrack_geotrack INTERFACE geotrack_core geotrack_vision geotrack_geo geotrack_media pugixml::pugixml
  nlohmann_json::nlohmann_json)

# The report writer (include/geotrack/report/): one self-contained HTML page per processed video
# and the batch's index page. Header-only; its page assets (src/report/) a generated header.
include(GeotrackReportAssets)
geotrack_generate_report_assets_header()
add_library(geotrack_report INTERFACE)
add_library(geotrack::report ALIAS geotrack_report)
set_target_properties(geotrack_report PROPERTIES EXPORT_NAME report)
target_include_directories(geotrack_report INTERFACE $<BUILD_INTERFACE:${GEOTRACK_GENERATED_INCLUDE_DIR}>)
target_link_libraries(geotrack_report INTERFACE geotrack_geotrack)

# The application layer (include/geotrack/app/): typed configurations, the YAML loader and the
# presets, the drivers (extract, georeference, batch) and the run-time choices. The one component
# that reads YAML (yaml-cpp); header-only like the rest, its presets a generated header.
find_package(yaml-cpp REQUIRED)
include(GeotrackPresets)
geotrack_generate_presets_header()
add_library(geotrack_app INTERFACE)
add_library(geotrack::app ALIAS geotrack_app)
set_target_properties(geotrack_app PROPERTIES EXPORT_NAME app)
target_include_directories(geotrack_app INTERFACE $<BUILD_INTERFACE:${GEOTRACK_GENERATED_INCLUDE_DIR}>)
target_link_libraries(geotrack_app INTERFACE geotrack_geotrack geotrack_report yaml-cpp)

# geotrack::instances (optional, compiled): the standard policy sets instantiated once - the
# paper's and the fast registrar, make_registrar's grid, geotrack's robust fitter, BoT-SORT with
# every shipped GMC policy and ByteTrack. Linking it defines GEOTRACK_INSTANCES, which turns the
# headers' `extern template` declarations on, so a translation unit that uses these types does not
# instantiate them again (docs/architecture.md, "Compile cost"). Header-only use needs none of it.
option(GEOTRACK_BUILD_INSTANCES "Build geotrack::instances (the standard policies compiled once)" ${GEOTRACK_TOP_LEVEL})
if(GEOTRACK_BUILD_INSTANCES)
  add_library(geotrack_instances STATIC
    ${CMAKE_CURRENT_SOURCE_DIR}/src/instances/registration.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/src/instances/robust.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/src/instances/tracking.cpp)
  add_library(geotrack::instances ALIAS geotrack_instances)
  set_target_properties(geotrack_instances PROPERTIES EXPORT_NAME instances POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(geotrack_instances PUBLIC geotrack_core geotrack_vision)
  target_compile_definitions(geotrack_instances PUBLIC GEOTRACK_INSTANCES)
endif()

# GDAL for the GIS exports (exports/gdal.hpp: GeoPackage, GeoJSON, FlatGeobuf). Optional: found ->
# geotrack::gis is defined, else the GIS exports are skipped with a message. It is not part of
# geotrack::geotrack, so targets that do not export to GIS formats keep their flags (and caches).
find_package(GDAL CONFIG QUIET)
if(NOT TARGET GDAL::GDAL)
  find_package(GDAL QUIET)
endif()
if(TARGET GDAL::GDAL)
  set(GEOTRACK_HAVE_GIS ON)
  add_library(geotrack_gis INTERFACE)
  add_library(geotrack::gis ALIAS geotrack_gis)
  set_target_properties(geotrack_gis PROPERTIES EXPORT_NAME gis)
  target_link_libraries(geotrack_gis INTERFACE geotrack_geo GDAL::GDAL)
  target_compile_definitions(geotrack_gis INTERFACE GEOTRACK_HAVE_GIS=1)
  message(STATUS "geotrack: GDAL ${GDAL_VERSION} found: geotrack::gis (GeoPackage, GeoJSON, FlatGeobuf exports)")
else()
  set(GEOTRACK_HAVE_GIS OFF)
  message(STATUS "geotrack: GDAL not found (Debian libgdal-dev): geotrack::gis and the GeoPackage/GeoJSON/FlatGeobuf exports are skipped")
endif()

# libxlsxwriter for the count workbook (measures/workbook.hpp). Optional like GDAL: found ->
# geotrack::xlsx is defined, else `measures` writes its CSV tables without the workbook.
pkg_check_modules(GEOTRACK_XLSX QUIET IMPORTED_TARGET xlsxwriter)
if(TARGET PkgConfig::GEOTRACK_XLSX)
  set(GEOTRACK_HAVE_XLSX ON)
  add_library(geotrack_xlsx INTERFACE)
  add_library(geotrack::xlsx ALIAS geotrack_xlsx)
  set_target_properties(geotrack_xlsx PROPERTIES EXPORT_NAME xlsx)
  target_link_libraries(geotrack_xlsx INTERFACE geotrack_geotrack PkgConfig::GEOTRACK_XLSX)
  target_compile_definitions(geotrack_xlsx INTERFACE GEOTRACK_HAVE_XLSX=1)
  message(STATUS "geotrack: libxlsxwriter ${GEOTRACK_XLSX_VERSION} found: geotrack::xlsx (the count workbook)")
else()
  set(GEOTRACK_HAVE_XLSX OFF)
  message(STATUS "geotrack: libxlsxwriter not found (Debian libxlsxwriter-dev): geotrack::xlsx and the count workbook are skipped")
endif()
