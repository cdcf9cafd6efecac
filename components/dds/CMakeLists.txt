# mrlc_dds: thin RAII helpers over Fast DDS 2.9 (participant with XML profiles and type registration,
# typed writer/reader, matching with a timeout, topic names), the component Node, and the one conversion
# point between IDL samples and the core library's types.
add_library(mrlc_dds STATIC
  src/node.cc
  src/participant.cc
  src/topics.cc)
# The trace chunks (trace.h) need only the IDL structs, no participant: a library of their own, so that their
# unit tests build without the rest of mrlc_dds and of the type support.
add_library(mrlc_dds_trace STATIC src/trace.cc)
target_include_directories(mrlc_dds_trace PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(mrlc_dds_trace PUBLIC mrlc_idl_types mrlc_core PRIVATE mrlc_warnings)
# The peer check (peers.h): Fast DDS's discovery types only, no participant, so that its unit tests drive it
# with discovery callbacks made by hand.
add_library(mrlc_dds_peers STATIC src/peers.cc)
target_include_directories(mrlc_dds_peers PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(mrlc_dds_peers PUBLIC fastrtps PRIVATE mrlc_environment spdlog::spdlog mrlc_warnings)
# DDS Security files of a keystore as participant properties; Fast DDS only, so mrlc_topic links it too.
add_library(mrlc_dds_security STATIC src/security.cc)
target_include_directories(mrlc_dds_security PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(mrlc_dds_security PUBLIC fastrtps PRIVATE mrlc_environment mrlc_warnings)

target_include_directories(mrlc_dds PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(mrlc_dds PUBLIC mrlc_dds_peers mrlc_dds_security mrlc_dds_trace mrlc_idl mrlc_component mrlc_core fastrtps fastcdr PRIVATE mrlc_warnings)
target_compile_definitions(mrlc_dds PRIVATE MRLC_DDS_PROFILES_DEFAULT="${MRLC_DDS_PROFILES}")

add_subdirectory(bench)
