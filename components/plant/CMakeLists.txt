add_executable(mrlc_plant main.cc)
target_link_libraries(mrlc_plant PRIVATE mrlc_dds mrlc_run_files yaml-cpp mrlc_warnings)
