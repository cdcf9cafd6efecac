# The plant role's DDS adapter (plant_node.h/.cc): a library, so that its tests drive it without the process.
add_library(mrlc_plant_node STATIC plant_node.cc)
target_include_directories(mrlc_plant_node PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(mrlc_plant_node PUBLIC mrlc_dds PRIVATE yaml-cpp mrlc_warnings)

add_executable(mrlc_plant main.cc)
target_link_libraries(mrlc_plant PRIVATE mrlc_plant_node mrlc_dds mrlc_run_files mrlc_warnings)
