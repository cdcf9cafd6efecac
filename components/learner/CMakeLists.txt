# The learner role's DDS adapter (learner_node.h/.cc): a library, so that its tests drive it without the process.
add_library(mrlc_learner_node STATIC learner_node.cc)
target_include_directories(mrlc_learner_node PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(mrlc_learner_node PUBLIC mrlc_dds PRIVATE mrlc_run_files yaml-cpp mrlc_warnings)

add_executable(mrlc_learner main.cc)
target_link_libraries(mrlc_learner PRIVATE mrlc_learner_node mrlc_dds mrlc_warnings)
