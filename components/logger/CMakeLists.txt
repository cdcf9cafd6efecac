# mrlc_logger: records every topic of one robot's run into the run directory (summary.csv, steps.csv,
# config.yaml, metadata.yaml), the same files as the in-process runner.
add_executable(mrlc_logger main.cc)
target_link_libraries(mrlc_logger PRIVATE mrlc_dds mrlc_run_files yaml-cpp mrlc_warnings)
target_compile_definitions(mrlc_logger PRIVATE MRLC_VERSION="${PROJECT_VERSION}")
