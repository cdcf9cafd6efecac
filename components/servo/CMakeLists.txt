add_executable(mrlc_servo main.cc)
target_link_libraries(mrlc_servo PRIVATE mrlc_dds mrlc_warnings)
