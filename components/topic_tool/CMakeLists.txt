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

# serve's schemas: the text of idl/mrlc.idl, built in (as the logger's run.mcap has it).
set(mrlc_topic_idl "${PROJECT_SOURCE_DIR}/idl/mrlc.idl")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${mrlc_topic_idl}")
file(READ "${mrlc_topic_idl}" MRLC_IDL_TEXT)
configure_file(idl_text.cc.in "${CMAKE_CURRENT_BINARY_DIR}/idl_text.cc" @ONLY)

# serve's WebSocket: websocketpp (Debian libwebsocketpp-dev, header only) over standalone asio (libasio-dev):
# a maintained implementation of RFC 6455 (framing, masking, close handshake, message size limit) instead
# of one of our own; standalone asio so that no Boost library is linked.
find_package(websocketpp REQUIRED)  # 0.8.2 in Debian 12 (its config accepts only an exact version)
find_path(MRLC_ASIO_INCLUDE_DIR asio.hpp REQUIRED)

# record and play (record.cc) write and read MCAP files with the project's own mrlc_mcap; serve (serve.cc)
# is the Foxglove WebSocket server.
add_executable(mrlc_topic main.cc record.cc serve.cc "${CMAKE_CURRENT_BINARY_DIR}/idl_text.cc")
target_include_directories(mrlc_topic SYSTEM PRIVATE ${MRLC_ASIO_INCLUDE_DIR} ${WEBSOCKETPP_INCLUDE_DIR})
target_include_directories(mrlc_topic PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(mrlc_topic PRIVATE ASIO_STANDALONE)
find_package(Threads REQUIRED)
target_link_libraries(mrlc_topic PRIVATE mrlc_topic_dds mrlc_topic_foxglove mrlc_mcap mrlc_dds_security mrlc_stop
                      CLI11::CLI11 Threads::Threads mrlc_warnings)
