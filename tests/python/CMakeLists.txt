# The Python package's pytest suites (Debian's python3-pytest), one ctest test per file, label
# python: they import geotrack from the build tree and compare with the built geotrack program.
file(GLOB geotrack_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test ${geotrack_python_tests})
  get_filename_component(name ${test} NAME_WE)
  add_test(NAME "python: ${name}"
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties("python: ${name}" PROPERTIES LABELS python SKIP_REGULAR_EXPRESSION "GEOTRACK-SKIPPED" TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${GEOTRACK_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;GEOTRACK_BINARY_DIR=${PROJECT_BINARY_DIR};GEOTRACK_DATA_DIR=${GEOTRACK_DATA_DIR};MPLBACKEND=Agg")
endforeach()
# test_wheel.py: `pip install .` with no package index (pyproject.toml, python/build_backend/),
# labels python and packaging. Its wheel build takes the compile commands of this build folder, so
# with the compiler cache warm it is a configure and a link; a cold cache compiles the module again.
if(TEST "python: test_wheel")
  set_tests_properties("python: test_wheel" PROPERTIES LABELS "python;packaging" TIMEOUT 1800)
endif()
