# The Python package geotrack (python/, docs/python.md): a pybind11 module plus a thin
# pure-Python layer, importable from build/python and installed by `cmake --install build
# --component python`. GEOTRACK_BUILD_PYTHON: AUTO (default) builds it in a top-level build
# without sanitizers when pybind11 and the Python 3 headers are found; ON requires them; OFF skips.
set(GEOTRACK_BUILD_PYTHON AUTO CACHE STRING "Build the Python package geotrack (python/): AUTO, ON or OFF")
set_property(CACHE GEOTRACK_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)
# Debian's interpreter (the one python3-pybind11, python3-numpy and python3-pandas serve), not
# whichever python3 comes first on PATH.
if(EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the geotrack package is built for")
endif()

set(_geotrack_python_required "")
if(GEOTRACK_BUILD_PYTHON STREQUAL "AUTO")
  set(_geotrack_python_try OFF)
  if(GEOTRACK_TOP_LEVEL AND NOT GEOTRACK_SANITIZE)
    set(_geotrack_python_try ON)
  endif()
elseif(GEOTRACK_BUILD_PYTHON)
  set(_geotrack_python_try ON)
  set(_geotrack_python_required REQUIRED)
else()
  set(_geotrack_python_try OFF)
endif()

if(_geotrack_python_try)
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module ${_geotrack_python_required})
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG ${_geotrack_python_required})
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    message(STATUS "geotrack: building the Python package for ${Python_EXECUTABLE} (${Python_VERSION}), pybind11 ${pybind11_VERSION}")
    add_subdirectory(python)
  else()
    message(STATUS "geotrack: the Python package is not built (needs pybind11-dev and python3-dev; scripts/install-deps)")
  endif()
endif()
