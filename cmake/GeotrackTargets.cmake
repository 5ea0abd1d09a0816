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

# FFmpeg's libraries for lossless remuxing (wrangling/remux.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GEOTRACK_LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
add_library(geotrack_media INTERFACE)
add_library(geotrack::media ALIAS geotrack_media)
set_target_properties(geotrack_media PROPERTIES EXPORT_NAME media)
target_link_libraries(geotrack_media INTERFACE geotrack_core PkgConfig::GEOTRACK_LIBAV)

# pugixml for the Pascal VOC reader (io/voc.hpp).
find_package(pugixml REQUIRED)

add_library(geotrack_geotrack INTERFACE)
add_library(geotrack::geotrack ALIAS geotrack_geotrack)
set_target_properties(geotrack_geotrack PROPERTIES EXPORT_NAME geotrack)
target_link_libraries(geotrack_geotrack INTERFACE geotrack_core geotrack_vision geotrack_geo geotrack_media pugixml::pugixml)
