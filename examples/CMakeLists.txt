add_subdirectory(geotrack)
