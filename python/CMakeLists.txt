# The perchland Python module: python/perchland (the package) plus the C++ core _perchland,
# assembled in ${PROJECT_BINARY_DIR}/python so that tests import it from the build tree,
# installed to PERCHLAND_PYTHON_INSTALL_DIR.
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(PERCHLAND_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the perchland Python package (relative to the prefix)")
set(package_dir ${PROJECT_BINARY_DIR}/python/perchland)

pybind11_add_module(_perchland NO_EXTRAS perchland_module.cc)
target_link_libraries(_perchland PRIVATE perchland::perchland)
target_compile_options(_perchland PRIVATE -Wall -Wextra)
target_compile_definitions(_perchland PRIVATE
  PERCHLAND_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  PERCHLAND_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/perchland")
set_target_properties(_perchland PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
configure_file(perchland/__init__.py ${package_dir}/__init__.py COPYONLY)

install(TARGETS _perchland LIBRARY DESTINATION ${PERCHLAND_PYTHON_INSTALL_DIR}/perchland)
install(FILES perchland/__init__.py DESTINATION ${PERCHLAND_PYTHON_INSTALL_DIR}/perchland)
