# mrlc_inprocess: the whole experiment in one process, no DDS (deploy/launch --in-process, --check).
add_executable(mrlc_inprocess main.cc)
target_link_libraries(mrlc_inprocess PRIVATE mrlc_core mrlc_physics_engines mrlc_config mrlc_run_files CLI11::CLI11 spdlog::spdlog mrlc_warnings)
target_compile_definitions(mrlc_inprocess PRIVATE MRLC_VERSION="${PROJECT_VERSION}")

# mrlc_bench_inprocess: speed of the in-process experiment as a ratio to real time (deploy/bench).
add_executable(mrlc_bench_inprocess bench.cc)
target_link_libraries(mrlc_bench_inprocess PRIVATE mrlc_core mrlc_physics_engines mrlc_config mrlc_run_files CLI11::CLI11 nlohmann_json::nlohmann_json mrlc_warnings)

# mrlc_bench_law: the model-based learning update's time between trials (learning.law: model_based).
add_executable(mrlc_bench_law bench_law.cc)
target_link_libraries(mrlc_bench_law PRIVATE mrlc_core mrlc_config CLI11::CLI11 mrlc_warnings)
