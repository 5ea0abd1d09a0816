# Provides the imported target GeographicLib::GeographicLib (Debian ships only a Find module that
# sets absolute paths; an imported target keeps the installed geotrack package relocatable).
if(NOT TARGET GeographicLib::GeographicLib)
  find_package(GeographicLib CONFIG QUIET)
endif()
if(NOT TARGET GeographicLib::GeographicLib)
  find_path(GEOTRACK_GEOGRAPHICLIB_INCLUDE_DIR GeographicLib/Config.h)
  find_library(GEOTRACK_GEOGRAPHICLIB_LIBRARY NAMES GeographicLib)
  if(NOT GEOTRACK_GEOGRAPHICLIB_INCLUDE_DIR OR NOT GEOTRACK_GEOGRAPHICLIB_LIBRARY)
    message(FATAL_ERROR "GeographicLib not found (Debian: apt-get install libgeographiclib-dev)")
  endif()
  add_library(GeographicLib::GeographicLib UNKNOWN IMPORTED)
  set_target_properties(GeographicLib::GeographicLib PROPERTIES
    IMPORTED_LOCATION "${GEOTRACK_GEOGRAPHICLIB_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${GEOTRACK_GEOGRAPHICLIB_INCLUDE_DIR}")
endif()
