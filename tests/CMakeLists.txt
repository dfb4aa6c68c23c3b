find_package(GTest REQUIRED)
include(GoogleTest)

function(perchland_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE perchland::perchland GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_compile_definitions(${name} PRIVATE
    PERCHLAND_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    PERCHLAND_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

perchland_test(model_test model_test.cc)
perchland_test(trim_test trim_test.cc)
perchland_test(yaml_loader_test yaml_loader_test.cc)
perchland_test(generation_test generation_test.cc)
perchland_test(studies_test studies_test.cc)
perchland_test(study_files_test study_files_test.cc)
perchland_test(record_readers_test record_readers_test.cc)
perchland_test(interior_point_test interior_point_test.cc)
perchland_test(trajectory_csv_test trajectory_csv_test.cc)
perchland_test(worker_team_test worker_team_test.cc)
perchland_test(continuation_test continuation_test.cc)
perchland_test(ocp_test ocp_test.cc)
perchland_test(tracking_test tracking_test.cc)
perchland_test(nmpc_allocation_test nmpc_allocation_test.cc)
perchland_test(replan_test replan_test.cc)
perchland_test(arrival_time_test arrival_time_test.cc)
perchland_test(tracking_solvers_test tracking_solvers_test.cc)
perchland_test(closed_loop_test closed_loop_test.cc)
perchland_test(faults_test faults_test.cc)
perchland_test(property_test property_test.cc)

# A consumer project built against the installed package (find_package(perchland)).
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${PROJECT_BINARY_DIR}/install_consumer
    "-DPYTHON=$<$<BOOL:${PERCHLAND_BUILD_PYTHON}>:${Python3_EXECUTABLE}>"
    -DPYTHON_DIR=${PERCHLAND_PYTHON_INSTALL_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 900)

# The module layers and the public/internal split of lib/ (tools/check_layering.py).
add_test(NAME layering
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh ${PROJECT_SOURCE_DIR})

# perch_generate end to end (exit codes, files, messages).
if(PERCHLAND_BUILD_APPS)
  add_test(NAME app_perch_generate
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_generate_test.sh
            $<TARGET_FILE:perch_generate> ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(app_perch_generate PROPERTIES TIMEOUT 600)
endif()

# perch_track end to end (files, recorded settings, bad flags and reference files).
if(PERCHLAND_BUILD_APPS)
  add_test(NAME app_perch_track
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_track_test.sh
            $<TARGET_FILE:perch_generate> $<TARGET_FILE:perch_track>)
  set_tests_properties(app_perch_track PROPERTIES TIMEOUT 600)
endif()

# perch_sweep's turbulence study end to end (files, bad flags).
if(PERCHLAND_BUILD_APPS)
  add_test(NAME app_perch_sweep
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_sweep_test.sh
            $<TARGET_FILE:perch_generate> $<TARGET_FILE:perch_sweep>)
  set_tests_properties(app_perch_sweep PROPERTIES TIMEOUT 600)
endif()

# The start grid: no start above the reference (tests/reference/start_study.csv).
if(PERCHLAND_BUILD_APPS)
  add_test(NAME start_study_reference
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/start_study_reference_test.sh
            $<TARGET_FILE:perch_sweep> ${PROJECT_SOURCE_DIR})
  set_tests_properties(start_study_reference PROPERTIES TIMEOUT 900)
endif()

# Failed writes (a file size limit) and files cut short: no result lost or faked.
if(PERCHLAND_BUILD_APPS)
  add_test(NAME app_disk_full
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_disk_full_test.sh
            $<TARGET_FILE:perch_generate> $<TARGET_FILE:perch_track> $<TARGET_FILE:perch_merge>
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(app_disk_full PROPERTIES TIMEOUT 600)
endif()

# Interrupted studies (SIGKILL, SIGINT) resume to the uninterrupted results.
if(PERCHLAND_BUILD_APPS)
  add_test(NAME app_resume
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_resume_test.sh
            $<TARGET_FILE:perch_generate> $<TARGET_FILE:perch_track> $<TARGET_FILE:perch_sweep>)
  set_tests_properties(app_resume PROPERTIES TIMEOUT 600)
endif()

# Sharded studies (GNU Parallel, Dask through the Python module, the Slurm scripts) merge to
# the single-process study; the merge's error paths.
if(PERCHLAND_BUILD_APPS AND PERCHLAND_BUILD_PYTHON)
  add_test(NAME app_shard
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_shard_test.sh
            $<TARGET_FILE:perch_generate> $<TARGET_FILE:perch_track> $<TARGET_FILE:perch_merge>
            ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/python $<TARGET_FILE:perch_sweep>)
  set_tests_properties(app_shard PROPERTIES TIMEOUT 900)
endif()

# The figure tool on a fixture made by the apps.
if(PERCHLAND_BUILD_APPS)
  add_test(NAME plot_tool
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_tool_test.sh
            $<TARGET_FILE:perch_generate> $<TARGET_FILE:perch_track> ${PROJECT_SOURCE_DIR}
            $<TARGET_FILE:perch_sweep>)
  set_tests_properties(plot_tool PROPERTIES TIMEOUT 600)
endif()
