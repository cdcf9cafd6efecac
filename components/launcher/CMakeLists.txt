# mrlc_launch: starts and supervises the roles of a deployment as separate processes (deploy/local.yaml).
# The logic is in mrlc_launcher, so the tests can use it; main.cc is the command line.
add_library(mrlc_launcher
  deployment.cc
  logging.cc
  output.cc
  plan.cc
  proc_state.cc
  process.cc
  record.cc
  shm.cc
  supervisor.cc
)
target_include_directories(mrlc_launcher PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrlc_launcher PUBLIC spdlog::spdlog mrlc_config PRIVATE mrlc_environment yaml-cpp mrlc_warnings)

add_executable(mrlc_launch main.cc)
target_link_libraries(mrlc_launch PRIVATE mrlc_launcher mrlc_config mrlc_physics_engines mrlc_run_files CLI11::CLI11 spdlog::spdlog mrlc_warnings)
target_compile_definitions(mrlc_launch PRIVATE MRLC_VERSION="${PROJECT_VERSION}")

# mrlc_discovery_server: the Fast DDS Discovery Server that mrlc_launch starts (discovery mode server); it
# registers the MRLC TypeObjects first (see discovery_server.cc for why not fast-discovery-server).
add_executable(mrlc_discovery_server discovery_server.cc)
target_link_libraries(mrlc_discovery_server PRIVATE mrlc_idl fastrtps fastcdr mrlc_warnings)
