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
  ocp/transcription.cc
  ocp/kkt_pieces.cc
  ocp/riccati.cc
  ocp/feasibility.cc
  ocp/interior_point.cc
  generation/verification.cc
  generation/phases.cc
  generation/continuation.cc
  generation/generation.cc
  tracking/dense_qp.cc
  tracking/tracking_sqp.cc
  tracking/nmpc.cc
  tracking/gusts.cc
  tracking/simulation.cc
  tracking/turbulence_study.cc
  studies/studies.cc
  io/yaml_loader.cc
  io/atomic_file.cc
  io/trajectory_csv.cc
  io/summary_json.cc
  io/simulation_io.cc
  io/monte_carlo_study.cc
  io/study_io.cc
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
if(PERCHLAND_NATIVE_ARCH)
  # The Jet and HessianJet arithmetic of the solvers vectorises over the derivative lanes: with
  # AVX2 the first-order evaluation is 2.7x and the second-order 1.8x faster (bench/).
  # AVX-512 left out: GCC 12 warns in its own intrinsics header for every Eigen reduction
  # (GCC bug 105593), for 30 % more speed.
  # PUBLIC: Eigen aligns and allocates by the instruction set, so every file that includes
  # perchland's headers (apps, tests, a consumer through find_package) is compiled the same way.
  target_compile_options(perchland PUBLIC -march=native -mno-avx512f)
endif()
# No floating-point contraction (GCC's default in GNU mode fuses a * b + c into one FMA where
# the inliner happens to bring them together): the iterates then follow the source's
# arithmetic, so a refactor that keeps the arithmetic keeps the results bit for bit, and a
# hard case does not move to another local optimum because a function was inlined
# differently. Measured at N = 845: Gauss-Newton iterations as fast, exact ones 4 % slower.
# PUBLIC: the templated model and solver code compiled in apps, tests and consumers follows
# the same rule. Eigen's explicit vector FMAs are not affected.
target_compile_options(perchland PUBLIC -ffp-contract=off)
set_target_properties(perchland PROPERTIES POSITION_INDEPENDENT_CODE ON)

install(TARGETS perchland EXPORT perchlandTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The public headers only: internal/ folders stay in the source tree.
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/perchland
  FILES_MATCHING PATTERN "*.h"
  PATTERN "internal" EXCLUDE)
