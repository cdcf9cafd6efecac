# mrlc_dds: thin RAII helpers over Fast DDS 2.9 (participant with XML profiles and type registration,
# typed writer/reader, matching with a timeout, topic names), the component Node, and the one conversion
# point between IDL samples and the core library's types.
add_library(mrlc_dds STATIC
  src/node.cc
  src/participant.cc
  src/peers.cc
  src/security.cc
  src/topics.cc
  src/trace.cc)
target_include_directories(mrlc_dds PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(mrlc_dds PUBLIC mrlc_idl mrlc_component mrlc_core fastrtps fastcdr PRIVATE mrlc_warnings)
target_compile_definitions(mrlc_dds PRIVATE MRLC_DDS_PROFILES_DEFAULT="${MRLC_DDS_PROFILES}")

add_subdirectory(bench)
