# mrlc_topic: list, echo, hz and info of the topics of any Fast DDS domain (like `ros2 topic`). It learns
# the types from the TypeObjects the writers announce and links no generated type support (no mrlc_idl).
# The printing and the rate statistics (no DDS) are a library of their own, for the unit tests.
add_library(mrlc_topic_format STATIC value.cc rate_stats.cc)
target_include_directories(mrlc_topic_format PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrlc_topic_format PRIVATE nlohmann_json::nlohmann_json yaml-cpp mrlc_warnings)

add_library(mrlc_topic_dds STATIC discovery.cc dynamic_value.cc type_text.cc)
target_include_directories(mrlc_topic_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrlc_topic_dds PUBLIC mrlc_topic_format fastrtps fastcdr PRIVATE mrlc_warnings)

# The Foxglove WebSocket protocol's messages (foxglove.websocket.v1), without a socket: unit-tested alone.
add_library(mrlc_topic_foxglove STATIC foxglove_protocol.cc)
target_include_directories(mrlc_topic_foxglove PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrlc_topic_foxglove PUBLIC nlohmann_json::nlohmann_json PRIVATE mrlc_warnings)

# record and play (record.cc) write and read MCAP files with the project's own mrlc_mcap.
add_executable(mrlc_topic main.cc record.cc)
target_link_libraries(mrlc_topic PRIVATE mrlc_topic_dds mrlc_mcap mrlc_dds_security mrlc_stop CLI11::CLI11 mrlc_warnings)
