# The run directory's files (summary.csv, steps.csv, the learner state, atomic text files, resume) and the
# live table, shared by the in-process runner, the learner and the logger.
add_library(mrlc_run_files src/run_files.cc src/table.cc)
target_include_directories(mrlc_run_files PUBLIC include)
target_link_libraries(mrlc_run_files PUBLIC mrlc_core PRIVATE mrlc_warnings)
