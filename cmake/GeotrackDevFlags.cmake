# Private flags for the project's own tests, examples and benchmarks; never exported.
add_library(geotrack_dev_flags INTERFACE)
target_compile_options(geotrack_dev_flags INTERFACE
  -Wall -Wextra -Wpedantic -Werror -Wno-deprecated-enum-enum-conversion -Wno-missing-field-initializers)
target_compile_definitions(geotrack_dev_flags INTERFACE GEOTRACK_ENABLE_ASSERTS)
if(GEOTRACK_SANITIZE)
  target_compile_options(geotrack_dev_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(geotrack_dev_flags INTERFACE -fsanitize=address,undefined)
endif()
find_program(GEOTRACK_CCACHE ccache)
if(GEOTRACK_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GEOTRACK_CCACHE} CACHE STRING "" FORCE)
endif()
