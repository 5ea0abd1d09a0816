# The geotrack command-line program: main.cpp plus one cmd_<name>.cpp per subcommand, each
# registering itself (GEOTRACK_REGISTER_COMMAND), so stages add commands without touching others.
find_package(CLI11 REQUIRED)

file(GLOB geotrack_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(geotrack_cli_commands ${geotrack_cli_sources})  # main.cpp and cmd_*.cpp (the unity build's units)

add_executable(geotrack_cli ${geotrack_cli_sources})
set_target_properties(geotrack_cli PROPERTIES OUTPUT_NAME geotrack RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# A unity build: CLI11 is header-only and its code (the App, Option, Formatter and Config classes)
# is compiled again in every translation unit that registers a command, ~9 s of a light
# command's 10 s; batches of commands compile it once per batch (docs/performance.md, "Compile
# cost"). So each cmd_<name>.cpp keeps its internals in `namespace cmd_<name>`, never in an
# anonymous namespace (checked here).
option(GEOTRACK_UNITY_CLI "Build the geotrack program as a unity build (batches of commands)" ON)
set(GEOTRACK_UNITY_CLI_GROUPS 4 CACHE STRING "Translation units of the geotrack program's unity build")
if(GEOTRACK_UNITY_CLI)
  # Round-robin over the sorted file names, so that neighbours (evaluate, extract, georeference:
  # the heaviest) land in different units and the units build in parallel in about equal time.
  set_target_properties(geotrack_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  list(SORT geotrack_cli_commands)
  set(i 0)
  foreach(src ${geotrack_cli_commands})
    math(EXPR group "${i} % ${GEOTRACK_UNITY_CLI_GROUPS}")
    set_source_files_properties(${src} PROPERTIES UNITY_GROUP "commands_${group}")
    math(EXPR i "${i} + 1")
  endforeach()
endif()
foreach(src ${geotrack_cli_commands})
  file(STRINGS ${src} anonymous REGEX "^namespace {")
  if(anonymous)
    message(FATAL_ERROR "${src}: an anonymous namespace; name it after the file (namespace cmd_<name>): "
                        "the program is a unity build")
  endif()
endforeach()
target_link_libraries(geotrack_cli PRIVATE geotrack::app ${GEOTRACK_INSTANCES_TARGET} geotrack_dev_flags CLI11::CLI11)
target_include_directories(geotrack_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_precompile_headers(geotrack_cli PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <opencv2/core.hpp>
  <opencv2/imgproc.hpp> <Eigen/Dense> <vector> <string> <filesystem>)
install(TARGETS geotrack_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/app/presets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/geotrack/presets)
# The GIS formats of `geotrack export` and `ortho-cutout` (GDAL): only cmd_export.cpp and
# cmd_ortho_cutout.cpp see GDAL's headers and the GEOTRACK_HAVE_GIS define, so the other commands'
# objects do not depend on whether GDAL exists.
if(TARGET geotrack::gis)
  get_target_property(_gdal_inc GDAL::GDAL INTERFACE_INCLUDE_DIRECTORIES)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cmd_export.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cmd_ortho_cutout.cpp PROPERTIES
    COMPILE_DEFINITIONS GEOTRACK_HAVE_GIS=1 INCLUDE_DIRECTORIES "${_gdal_inc}" SKIP_PRECOMPILE_HEADERS ON
    SKIP_UNITY_BUILD_INCLUDE ON)
  target_link_libraries(geotrack_cli PRIVATE GDAL::GDAL)
endif()
# The count workbook of `geotrack measures` (libxlsxwriter): only cmd_measures.cpp sees it.
if(TARGET geotrack::xlsx)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cmd_measures.cpp PROPERTIES
    COMPILE_DEFINITIONS GEOTRACK_HAVE_XLSX=1 SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUDE ON)
  target_link_libraries(geotrack_cli PRIVATE PkgConfig::GEOTRACK_XLSX)
endif()
