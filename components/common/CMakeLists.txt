# What every DDS component shares: command line, configuration, logging, signals. No DDS here either.
# mrlc_stop (SIGINT/SIGTERM -> stop_requested) needs nothing else, so tools link it alone (mrlc_topic).
add_library(mrlc_stop src/stop.cc)
target_include_directories(mrlc_stop PUBLIC include)
target_link_libraries(mrlc_stop PRIVATE mrlc_warnings)
find_package(Threads REQUIRED)
target_link_libraries(mrlc_stop PUBLIC Threads::Threads)

# The launcher/DDS environment contract (environment.h): header only, for the launcher, the DDS layer, tools.
add_library(mrlc_environment INTERFACE)
target_include_directories(mrlc_environment INTERFACE include)

add_library(mrlc_component src/component.cc)
target_include_directories(mrlc_component PUBLIC include)
target_link_libraries(mrlc_component PUBLIC mrlc_stop mrlc_config CLI11::CLI11 spdlog::spdlog PRIVATE mrlc_warnings)
