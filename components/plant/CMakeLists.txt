# The plant's physics engines (physics_engines.h): plant.engine chooses one, for the in-process runner and
# the plant role alike.
add_library(mrlc_physics_engines STATIC physics_engines.cc)
target_include_directories(mrlc_physics_engines PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(mrlc_physics_engines PUBLIC mrlc_core PRIVATE mrlc_mujoco mrlc_warnings)

# The plant role's DDS adapter (plant_node.h/.cc): a library, so that its tests drive it without the process.
add_library(mrlc_plant_node STATIC plant_node.cc)
target_include_directories(mrlc_plant_node PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(mrlc_plant_node PUBLIC mrlc_dds PRIVATE yaml-cpp mrlc_warnings)

add_executable(mrlc_plant main.cc)
target_link_libraries(mrlc_plant PRIVATE mrlc_plant_node mrlc_physics_engines mrlc_dds mrlc_run_files mrlc_warnings)
