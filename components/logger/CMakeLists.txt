# mrlc_logger: records every topic of one robot's run into the run directory (summary.csv, steps.csv,
# config.yaml, metadata.yaml; run.mcap with recording.mcap: true).
# run.mcap's schemas are the text of idl/mrlc.idl, the file the type support is generated from, built in.
set(mrlc_logger_idl "${PROJECT_SOURCE_DIR}/idl/mrlc.idl")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${mrlc_logger_idl}")
file(READ "${mrlc_logger_idl}" MRLC_IDL_TEXT)
configure_file(mrlc_idl_text.cc.in "${CMAKE_CURRENT_BINARY_DIR}/mrlc_idl_text.cc" @ONLY)

add_executable(mrlc_logger main.cc run_recording.cc "${CMAKE_CURRENT_BINARY_DIR}/mrlc_idl_text.cc")
target_include_directories(mrlc_logger PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(mrlc_logger PRIVATE mrlc_dds mrlc_run_files mrlc_mcap yaml-cpp mrlc_warnings)
target_compile_definitions(mrlc_logger PRIVATE MRLC_VERSION="${PROJECT_VERSION}")
