add_executable(perch_generate perch_generate.cc app_common.cc)
target_link_libraries(perch_generate PRIVATE perchland::perchland gflags)
target_compile_options(perch_generate PRIVATE -Wall -Wextra)
target_compile_definitions(perch_generate PRIVATE
  PERCHLAND_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  PERCHLAND_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/perchland")
install(TARGETS perch_generate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(perch_track perch_track.cc app_common.cc)
target_link_libraries(perch_track PRIVATE perchland::perchland gflags)
target_compile_options(perch_track PRIVATE -Wall -Wextra)
target_compile_definitions(perch_track PRIVATE
  PERCHLAND_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  PERCHLAND_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/perchland")
install(TARGETS perch_track RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(perch_sweep perch_sweep.cc app_common.cc)
target_link_libraries(perch_sweep PRIVATE perchland::perchland gflags nlohmann_json::nlohmann_json)
target_compile_options(perch_sweep PRIVATE -Wall -Wextra)
target_compile_definitions(perch_sweep PRIVATE
  PERCHLAND_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  PERCHLAND_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/perchland")
install(TARGETS perch_sweep RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
