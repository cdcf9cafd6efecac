add_executable(mrlc_learner main.cc)
target_link_libraries(mrlc_learner PRIVATE mrlc_dds mrlc_run_files yaml-cpp mrlc_warnings)
