add_executable(generation_bench generation_bench.cc)
target_link_libraries(generation_bench PRIVATE perchland::perchland benchmark::benchmark)
target_compile_options(generation_bench PRIVATE -Wall -Wextra)
target_compile_definitions(generation_bench PRIVATE PERCHLAND_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

add_executable(nmpc_bench nmpc_bench.cc)
target_link_libraries(nmpc_bench PRIVATE perchland::perchland benchmark::benchmark)
target_compile_options(nmpc_bench PRIVATE -Wall -Wextra)
target_compile_definitions(nmpc_bench PRIVATE PERCHLAND_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
