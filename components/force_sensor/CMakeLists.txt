# The force-sensor role, two executables that share ForceSensorNode: the configured noise chain, and the
# replay of recorded readings (a noise trace, or a recorded run's measured forces).
add_executable(mrlc_force_sensor main.cc)
target_link_libraries(mrlc_force_sensor PRIVATE mrlc_dds mrlc_warnings)
# A recorded run's readings (recorded_readings.h): the MCAP reader and the generated type support, no
# participant, so that its unit tests (tests/force_sensor) need no DDS.
add_library(mrlc_recorded_readings STATIC recorded_readings.cc)
target_include_directories(mrlc_recorded_readings PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(mrlc_recorded_readings PUBLIC mrlc_core PRIVATE mrlc_idl mrlc_dds_trace mrlc_mcap spdlog::spdlog
                                                                      mrlc_warnings)
add_executable(mrlc_force_replay replay_main.cc)
target_link_libraries(mrlc_force_replay PRIVATE mrlc_dds mrlc_recorded_readings mrlc_warnings)
