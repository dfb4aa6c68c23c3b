# libFuzzer targets of every parser a user's file or flag reaches (PERCHLAND_FUZZ=ON, clang;
# scripts/test.sh --fuzz SECONDS builds and runs them). The whole project is compiled with
# coverage, AddressSanitizer and UndefinedBehaviorSanitizer (the top-level CMakeLists.txt);
# the targets link libFuzzer's main.
foreach(name fuzz_aircraft_yaml fuzz_scenario_yaml fuzz_trajectory_csv fuzz_records
             fuzz_shard_merge)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE perchland::perchland)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_compile_definitions(fuzz_shard_merge PRIVATE
  PERCHLAND_FUZZ_SHARD_SEED="${CMAKE_CURRENT_SOURCE_DIR}/shard_seed")
add_executable(fuzz_flags fuzz_flags.cc ${PROJECT_SOURCE_DIR}/apps/app_common.cc)
target_include_directories(fuzz_flags PRIVATE ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(fuzz_flags PRIVATE perchland::perchland gflags)
target_link_options(fuzz_flags PRIVATE -fsanitize=fuzzer)
