# The library, one folder a module, headers and sources side by side:
#   model/ problem/ ocp/ generation/ tracking/ studies/ io/   (public headers: the API)
#   <module>/internal/, internal/                              (not installed)
# The build tree sees lib/ as include/perchland (a link), so that every file includes
# "perchland/<module>/<header>.h" as an installed consumer does.
add_library(perchland
  internal/worker_team.cc
  model/dynamics.cc
  model/aircraft_params.cc
  model/trim.cc
  problem/scenario.cc
  problem/plant.cc
  ocp/costs.cc
  ocp/ocp_factory.cc
  ocp/transcription.cc
  ocp/kkt_pieces.cc
  ocp/riccati.cc
  ocp/feasibility.cc
  ocp/interior_point.cc
  generation/verification.cc
  generation/phases.cc
  generation/arrival_time.cc
  generation/continuation.cc
  generation/generation.cc
  generation/replan.cc
  tracking/dense_qp.cc
  tracking/dual_active_set_qp.cc
  tracking/tracking_sqp.cc
  tracking/nmpc.cc
  tracking/gusts.cc
  tracking/sensors.cc
  tracking/state_estimator.cc
  tracking/faults.cc
  tracking/arrival_prediction.cc
  tracking/go_around.cc
  tracking/in_flight_replan.cc
  tracking/simulation.cc
  tracking/turbulence_study.cc
  tracking/robustness_study.cc
  studies/studies.cc
  io/yaml_loader.cc
  io/atomic_file.cc
  io/trajectory_csv.cc
  io/summary_json.cc
  io/simulation_io.cc
  io/monte_carlo_study.cc
  io/study_io.cc
  io/data_files.cc
  io/study_directory.cc
  io/generation_study.cc
  io/series_study.cc
)
add_library(perchland::perchland ALIAS perchland)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/include/perchland SYMBOLIC)
target_include_directories(perchland PUBLIC
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(perchland
  PUBLIC Ceres::ceres Eigen3::Eigen glog::glog Threads::Threads
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
target_compile_options(perchland PRIVATE -Wall -Wextra)
# Where BundledDataFile (io/data_files.h) looks: the source tree, then the install prefix.
set_source_files_properties(io/data_files.cc PROPERTIES COMPILE_DEFINITIONS
  "PERCHLAND_SOURCE_DATA_DIR=\"${PROJECT_SOURCE_DIR}/data\";PERCHLAND_INSTALL_DATA_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/perchland\"")
if(PERCHLAND_NATIVE_ARCH)
  # The Jet and HessianJet arithmetic of the solvers vectorises over the derivative lanes: with
  # AVX2 the first-order evaluation is 2.7x and the second-order 1.8x faster (bench/).
  # AVX-512 left out: GCC 12 warns in its own intrinsics header for every Eigen reduction
  # (GCC bug 105593), for 30 % more speed.
  # PUBLIC: Eigen aligns and allocates by the instruction set, so every file that includes
  # perchland's headers (apps, tests, a consumer through find_package) is compiled the same way.
  target_compile_options(perchland PUBLIC -march=native -mno-avx512f)
endif()
# Copies and zero-fills of known size as inline vector loops instead of calls to libc's
# memcpy / memset: a HessianJet<6> is 224 bytes, the model's templated code copies and
# default-constructs one at every step of an expression, and the calls were 21 % (memmove) and
# 2.5 % (memset) of an exact-Hessian iteration (perf; the gain in docs/results.md, "Measurements
# behind code choices"). Only the library's own objects; the results are bit for bit the same
# (copies only).
# glibc's vector math library (libmvec): with AVX2, the trial points of the line searches
# integrate four arcs per pass of the model (internal/pack4.h), its sin, cos, exp and atan2 on
# the four lanes at once. Without it (or without AVX2) the lanes are a loop.
include(CheckCXXSourceCompiles)
if(PERCHLAND_NATIVE_ARCH)
  set(CMAKE_REQUIRED_FLAGS "-march=native -mno-avx512f")
endif()
set(CMAKE_REQUIRED_LIBRARIES mvec)
check_cxx_source_compiles([=[
#include <immintrin.h>
extern "C" __m256d _ZGVdN4vv_atan2(__m256d, __m256d);
extern "C" __m256d _ZGVdN4v_sin(__m256d);
int main() {
  const __m256d x = _ZGVdN4v_sin(_ZGVdN4vv_atan2(_mm256_set1_pd(1.0), _mm256_set1_pd(2.0)));
  return _mm256_cvtsd_f64(x) > 0.0 ? 0 : 1;
}
]=] PERCHLAND_HAVE_LIBMVEC)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LIBRARIES)
if(PERCHLAND_HAVE_LIBMVEC)
  # PUBLIC: every file that includes internal/pack4.h (the tests, the benchmarks) must see the
  # one definition of Pack4 the library has (the one-definition rule).
  # Build interface only: internal/ is not installed, so no consumer of the package sees Pack4.
  target_compile_definitions(perchland PUBLIC $<BUILD_INTERFACE:PERCHLAND_HAVE_LIBMVEC>)
  target_link_libraries(perchland PRIVATE mvec)
endif()
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mmemcpy-strategy=vector_loop:1024:noalign,libcall:-1:noalign"
                        PERCHLAND_HAS_MEMCPY_STRATEGY)
if(PERCHLAND_HAS_MEMCPY_STRATEGY)
  target_compile_options(perchland PRIVATE
    -mmemcpy-strategy=vector_loop:1024:noalign,libcall:-1:noalign
    -mmemset-strategy=vector_loop:1024:noalign,libcall:-1:noalign)
endif()
# No floating-point contraction (GCC's default in GNU mode fuses a * b + c into one FMA where
# the inliner happens to bring them together): the iterates then follow the source's
# arithmetic, so a refactor that keeps the arithmetic keeps the results bit for bit, and a
# hard case does not move to another local optimum because a function was inlined
# differently. Measured at N = 845: Gauss-Newton iterations as fast, exact ones 4 % slower.
# The templated model and solver code compiled in the apps and tests follows the same rule
# (build interface); an installed package leaves a consumer's own flags alone. Eigen's explicit
# vector FMAs are not affected.
target_compile_options(perchland PRIVATE -ffp-contract=off)
target_compile_options(perchland INTERFACE $<BUILD_INTERFACE:-ffp-contract=off>)
set_target_properties(perchland PROPERTIES POSITION_INDEPENDENT_CODE ON)

install(TARGETS perchland EXPORT perchlandTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The public headers only: internal/ folders stay in the source tree.
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/perchland
  FILES_MATCHING PATTERN "*.h"
  PATTERN "internal" EXCLUDE)
