# The force-sensor role, two executables that share ForceSensorNode: the configured noise chain, and the
# replay of recorded readings (a noise trace, or a recorded run's measured forces).
# Its DDS adapter (force_sensor_node.h/.cc: what does not depend on the noise compiled once): a library, so
# that its tests drive it without the process.
add_library(mrlc_force_sensor_node STATIC force_sensor_node.cc)
target_include_directories(mrlc_force_sensor_node PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(mrlc_force_sensor_node PUBLIC mrlc_dds PRIVATE mrlc_warnings)

add_executable(mrlc_force_sensor main.cc)
target_link_libraries(mrlc_force_sensor PRIVATE mrlc_force_sensor_node mrlc_dds mrlc_warnings)
# A recorded run's readings (recorded_readings.h) and a noise trace (replayed_noise.h): the MCAP reader and
# the generated type support, no participant, so that their unit tests (tests/force_sensor) need no DDS.
add_library(mrlc_recorded_readings STATIC recorded_readings.cc replayed_noise.cc)
target_include_directories(mrlc_recorded_readings PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(mrlc_recorded_readings PUBLIC mrlc_core PRIVATE mrlc_idl mrlc_dds_trace mrlc_mcap spdlog::spdlog
                                                                      mrlc_warnings)
add_executable(mrlc_force_replay replay_main.cc)
target_link_libraries(mrlc_force_replay PRIVATE mrlc_force_sensor_node mrlc_dds mrlc_recorded_readings mrlc_warnings)
