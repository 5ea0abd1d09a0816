# The compiled module geotrack._geotrack and the pure-Python package around it, laid out in
# ${PROJECT_BINARY_DIR}/python/geotrack so that PYTHONPATH=build/python imports it.
set(GEOTRACK_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "Build-tree folder of the geotrack Python package")
file(GLOB geotrack_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation of this large module (link time) and no stripping.
pybind11_add_module(geotrack_python MODULE NO_EXTRAS ${geotrack_python_sources})
set_target_properties(geotrack_python PROPERTIES OUTPUT_NAME _geotrack LIBRARY_OUTPUT_DIRECTORY ${GEOTRACK_PYTHON_DIR}/geotrack)
target_link_libraries(geotrack_python PRIVATE geotrack::app ${GEOTRACK_INSTANCES_TARGET}
  $<TARGET_NAME_IF_EXISTS:geotrack_dev_flags>)
target_include_directories(geotrack_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The count workbook of geotrack.measures (libxlsxwriter): only bind_measures.cpp sees it.
if(TARGET geotrack::xlsx)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/bind_measures.cpp PROPERTIES
    COMPILE_DEFINITIONS GEOTRACK_HAVE_XLSX=1 SKIP_PRECOMPILE_HEADERS ON)
  target_link_libraries(geotrack_python PRIVATE PkgConfig::GEOTRACK_XLSX)
endif()
target_precompile_headers(geotrack_python PRIVATE <pybind11/pybind11.h> <pybind11/numpy.h> <pybind11/stl.h>
  <nlohmann/json.hpp> <yaml-cpp/yaml.h> <opencv2/core.hpp> <opencv2/imgproc.hpp> <Eigen/Dense>
  <vector> <string> <filesystem>)

# The pure-Python layer, copied beside the module (kept in sync at every build).
file(GLOB geotrack_python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/geotrack/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/geotrack/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/geotrack/py.typed)
set(geotrack_python_copies "")
foreach(f ${geotrack_python_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${GEOTRACK_PYTHON_DIR}/geotrack/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${GEOTRACK_PYTHON_DIR}/geotrack/${name}
    DEPENDS ${f} VERBATIM)
  list(APPEND geotrack_python_copies ${GEOTRACK_PYTHON_DIR}/geotrack/${name})
endforeach()
add_custom_target(geotrack_python_files ALL DEPENDS ${geotrack_python_copies})
add_dependencies(geotrack_python geotrack_python_files)

# `cmake --install build --component python` puts the package where Debian's python3 finds it
# (<prefix>/lib/python3.X/dist-packages; /usr/local by default).
set(GEOTRACK_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Install folder of the Python package, relative to the prefix")
install(TARGETS geotrack_python LIBRARY DESTINATION ${GEOTRACK_PYTHON_INSTALL_DIR}/geotrack COMPONENT python)
install(FILES ${geotrack_python_files} DESTINATION ${GEOTRACK_PYTHON_INSTALL_DIR}/geotrack COMPONENT python)
