cmake_minimum_required(VERSION 3.16)
project(perchland VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Tests, benchmarks and the Python module by default only when perchland is the top-level
# project (not when a consumer adds it with add_subdirectory or FetchContent).
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(PERCHLAND_TOP_LEVEL ON)
else()
  set(PERCHLAND_TOP_LEVEL OFF)
endif()
option(PERCHLAND_BUILD_TESTS "Build the GoogleTest suite" ${PERCHLAND_TOP_LEVEL})
option(PERCHLAND_BUILD_APPS "Build the command-line apps" ${PERCHLAND_TOP_LEVEL})
option(PERCHLAND_BUILD_BENCH "Build the Google Benchmark programs" ${PERCHLAND_TOP_LEVEL})
option(PERCHLAND_BUILD_PYTHON "Build the perchland Python module (pybind11)" ${PERCHLAND_TOP_LEVEL})
option(PERCHLAND_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Off by default: a build (and an installed package) that runs on any x86-64 CPU. The scripts
# turn it on for this machine (scripts/build.sh says so); then every file that includes
# perchland's headers must be compiled for the same instruction set (Eigen's alignment), and
# the installed package's interface carries the flags.
option(PERCHLAND_NATIVE_ARCH
       "Compile for this machine's instruction set (-march=native); the binaries then need this CPU"
       OFF)


# libFuzzer targets (tests/fuzz/): clang only; everything compiled with coverage and the
# sanitizers, nothing else built.
option(PERCHLAND_FUZZ "Build the libFuzzer targets of the parsers (clang)" OFF)
if(PERCHLAND_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PERCHLAND_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# ThreadSanitizer (scripts/test.sh --tsan runs the tests that start threads under it).
option(PERCHLAND_TSAN "Build with ThreadSanitizer" OFF)
if(PERCHLAND_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
endif()

if(PERCHLAND_SANITIZE)
  # Everything this project compiles; the Debian libraries (Ceres, glog, yaml-cpp) are not.
  # Any report fails the run (no recovery), so a finding cannot pass unnoticed.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Ceres 2.1 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(gflags REQUIRED)
find_package(Threads REQUIRED)

include(GNUInstallDirs)

if(PERCHLAND_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(lib)
if(PERCHLAND_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(PERCHLAND_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(PERCHLAND_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(PERCHLAND_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(PERCHLAND_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ skipped")
  endif()
endif()

# Installable package: find_package(perchland CONFIG REQUIRED) -> perchland::perchland.
include(CMakePackageConfigHelpers)
install(EXPORT perchlandTargets NAMESPACE perchland::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/perchland)
configure_package_config_file(cmake/perchlandConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/perchlandConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/perchland)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/perchlandConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/perchlandConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/perchlandConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/perchland)
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/perchland)

# A Debian package of what is installed (cpack -G DEB in the build tree; scripts/test.sh
# --package builds it portable and checks it). Its dependencies are the Debian packages the
# installed interface and the apps need.
set(CPACK_PACKAGE_NAME perchland)
set(CPACK_PACKAGE_VENDOR "perchland")
set(CPACK_PACKAGE_CONTACT "perchland maintainers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Deep-stall perch landing of a fixed-wing UAV: optimal trajectory and NMPC tracking")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libceres-dev, libeigen3-dev, libgoogle-glog-dev, libgflags-dev, libyaml-cpp-dev, nlohmann-json3-dev")
if(PERCHLAND_BUILD_PYTHON)
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", python3, python3-numpy")
endif()
if(PERCHLAND_NATIVE_ARCH)
  message(STATUS "PERCHLAND_NATIVE_ARCH=ON: a package of this build (cpack) runs on this CPU only")
endif()
include(CPack)
