add_library(perchland
  src/dynamics.cc
  src/trim.cc
  src/scenario.cc
  src/yaml_loader.cc
  src/transcription.cc
  src/kkt_pieces.cc
  src/interior_point.cc
  src/verification.cc
  src/phases.cc
  src/generation.cc
  src/trajectory_csv.cc
  src/atomic_file.cc
  src/summary_json.cc
  src/dense_qp.cc
  src/tracking_sqp.cc
  src/nmpc.cc
  src/gusts.cc
  src/simulation.cc
  src/turbulence_study.cc
  src/simulation_io.cc
  src/studies.cc
  src/study_io.cc
)
add_library(perchland::perchland ALIAS perchland)
target_include_directories(perchland PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(perchland
  PUBLIC Ceres::ceres Eigen3::Eigen glog::glog
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
target_compile_options(perchland PRIVATE -Wall -Wextra)
set_target_properties(perchland PROPERTIES POSITION_INDEPENDENT_CODE ON)

install(TARGETS perchland EXPORT perchlandTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
