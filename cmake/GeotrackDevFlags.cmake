# Private flags for the project's own tests, examples and benchmarks; never exported.
add_library(geotrack_dev_flags INTERFACE)
target_compile_options(geotrack_dev_flags INTERFACE
  -Wall -Wextra -Wpedantic -Werror -Wno-deprecated-enum-enum-conversion -Wno-missing-field-initializers)
target_compile_definitions(geotrack_dev_flags INTERFACE GEOTRACK_ENABLE_ASSERTS)
# GCC 12 reports false -Wrestrict and -Wstringop-overflow positives inside libstdc++'s
# std::string at -O3 (GCC bugs 105329, 105651: `"text" + std::string` once inlined, here and there
# depending on the inliner's choices); keep them as warnings there so -Werror does not stop the
# Release builds.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(geotrack_dev_flags INTERFACE -Wno-error=restrict -Wno-error=stringop-overflow)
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
