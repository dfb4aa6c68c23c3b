# Installs the already-built tree into a scratch prefix (or, with -DPREFIX=..., takes a prefix
# installed otherwise: the Debian package unpacked), then configures, builds and runs a tiny
# planner that uses find_package(perchland CONFIG REQUIRED).
file(REMOVE_RECURSE ${WORK_DIR})
if(NOT PREFIX)
  set(PREFIX ${WORK_DIR}/prefix)
  execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${PREFIX}
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install failed")
  endif()
endif()
# Only the public API is installed.
if(NOT EXISTS ${PREFIX}/include/perchland/tracking/nmpc.h)
  message(FATAL_ERROR "public header perchland/tracking/nmpc.h not installed")
endif()
file(GLOB_RECURSE internal_headers ${PREFIX}/include/perchland/*internal*)
if(internal_headers)
  message(FATAL_ERROR "internal headers installed: ${internal_headers}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install_consumer
                -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${PREFIX}
                -DCMAKE_BUILD_TYPE=Release RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer failed")
endif()
execute_process(COMMAND ${WORK_DIR}/build/consumer ${PREFIX}/share/perchland
                RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer failed")
endif()
# The Python package, when built: importable from the prefix alone.
if(PYTHON)
  set(site ${PREFIX}/${PYTHON_DIR})
  execute_process(
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${site} ${PYTHON} -c
            "import perchland; assert perchland.__file__.startswith('${site}'), perchland.__file__; s = perchland.load_scenario(); print('python:', perchland.__file__, s)"
    WORKING_DIRECTORY ${WORK_DIR}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the installed Python package does not import: ${err}")
  endif()
endif()
