# mrlc_logger: records every topic of one robot's run into the run directory (summary.csv, steps.csv,
# config.yaml, metadata.yaml; run.mcap with recording.mcap: true).
# run.mcap's schemas are the text of idl/mrlc.idl, the file the type support is generated from, built in.
set(mrlc_logger_idl "${PROJECT_SOURCE_DIR}/idl/mrlc.idl")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${mrlc_logger_idl}")
file(READ "${mrlc_logger_idl}" MRLC_IDL_TEXT)
configure_file(mrlc_idl_text.cc.in "${CMAKE_CURRENT_BINARY_DIR}/mrlc_idl_text.cc" @ONLY)

# The logger role's DDS adapter (logger_node.h/.cc) and its run.mcap (run_recording.h/.cc): a library, so that
# its tests drive it without the process.
add_library(mrlc_logger_node STATIC logger_node.cc run_recording.cc "${CMAKE_CURRENT_BINARY_DIR}/mrlc_idl_text.cc")
target_include_directories(mrlc_logger_node PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(mrlc_logger_node PUBLIC mrlc_dds mrlc_run_files mrlc_mcap PRIVATE yaml-cpp mrlc_warnings)
target_compile_definitions(mrlc_logger_node PRIVATE MRLC_VERSION="${PROJECT_VERSION}")

add_executable(mrlc_logger main.cc)
target_link_libraries(mrlc_logger PRIVATE mrlc_logger_node mrlc_dds mrlc_run_files mrlc_warnings)
