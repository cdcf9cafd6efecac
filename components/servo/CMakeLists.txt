# The servo role's DDS adapter (servo_node.h/.cc): a library, so that its tests drive it without the process.
add_library(mrlc_servo_node STATIC servo_node.cc)
target_include_directories(mrlc_servo_node PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(mrlc_servo_node PUBLIC mrlc_dds PRIVATE mrlc_warnings)

add_executable(mrlc_servo main.cc)
target_link_libraries(mrlc_servo PRIVATE mrlc_servo_node mrlc_dds mrlc_warnings)
