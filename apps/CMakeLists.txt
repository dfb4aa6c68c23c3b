# perchland_app(NAME [extra libraries...]): a thin gflags app over the library.
function(perchland_app name)
  add_executable(${name} ${name}.cc app_common.cc)
  target_link_libraries(${name} PRIVATE perchland::perchland gflags ${ARGN})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

perchland_app(perch_generate)
perchland_app(perch_track)
perchland_app(perch_sweep nlohmann_json::nlohmann_json)
perchland_app(perch_merge nlohmann_json::nlohmann_json)
