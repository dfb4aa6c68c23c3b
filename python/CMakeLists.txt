# The perchland Python module: python/perchland (the package) plus the C++ core _perchland,
# assembled in ${PROJECT_BINARY_DIR}/python so that tests import it from the build tree,
# installed to PERCHLAND_PYTHON_INSTALL_DIR.
# Debian's interpreter by default: python3-numpy and python3-pytest are installed for it.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python of the perchland module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(PERCHLAND_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the perchland Python package (relative to the prefix)")
set(package_dir ${PROJECT_BINARY_DIR}/python/perchland)

pybind11_add_module(_perchland NO_EXTRAS perchland_module.cc bindings_common.cc bind_problem.cc
                    bind_generation.cc bind_tracking.cc)
target_link_libraries(_perchland PRIVATE perchland::perchland)
target_compile_options(_perchland PRIVATE -Wall -Wextra)
set_target_properties(_perchland PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
configure_file(perchland/__init__.py ${package_dir}/__init__.py COPYONLY)

install(TARGETS _perchland LIBRARY DESTINATION ${PERCHLAND_PYTHON_INSTALL_DIR}/perchland)
install(FILES perchland/__init__.py DESTINATION ${PERCHLAND_PYTHON_INSTALL_DIR}/perchland)

# The pytest suite: the module against the apps on the nominal case, shapes, error paths.
if(PERCHLAND_BUILD_TESTS AND PERCHLAND_BUILD_APPS)
  add_test(NAME python_module
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_module PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PERCH_GENERATE=$<TARGET_FILE:perch_generate>;PERCH_TRACK=$<TARGET_FILE:perch_track>")
  # The example plots one landing.
  add_test(NAME python_example
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/landing.py
            --out ${PROJECT_BINARY_DIR}/python/landing.png)
  set_tests_properties(python_example PROPERTIES TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python" PASS_REGULAR_EXPRESSION "wrote .*landing.png")
endif()
