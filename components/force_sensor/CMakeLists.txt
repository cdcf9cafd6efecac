# The force-sensor role, two executables that share ForceSensorNode: the configured noise chain, and the
# replay of a recorded noise trace.
add_executable(mrlc_force_sensor main.cc)
target_link_libraries(mrlc_force_sensor PRIVATE mrlc_dds mrlc_warnings)
add_executable(mrlc_force_replay replay_main.cc)
target_link_libraries(mrlc_force_replay PRIVATE mrlc_dds mrlc_warnings)
