# Private flags for the project's own tests, examples and benchmarks; never exported.
add_library(geotrack_dev_flags INTERFACE)
target_compile_options(geotrack_dev_flags INTERFACE
  -Wall -Wextra -Wpedantic -Werror -Wno-deprecated-enum-enum-conversion -Wno-missing-field-initializers)
target_compile_definitions(geotrack_dev_flags INTERFACE GEOTRACK_ENABLE_ASSERTS)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string at -O3 (GCC bug
# 105329); keep them as warnings there so -Werror does not stop the Release benchmark build.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(geotrack_dev_flags INTERFACE -Wno-error=restrict)
endif()
if(GEOTRACK_SANITIZE)
  target_compile_options(geotrack_dev_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(geotrack_dev_flags INTERFACE -fsanitize=address,undefined)
endif()
find_program(GEOTRACK_CCACHE ccache)
if(GEOTRACK_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GEOTRACK_CCACHE} CACHE STRING "" FORCE)
endif()
