# What every DDS component shares: command line, configuration, logging, signals. No DDS here either.
add_library(mrlc_component src/component.cc)
target_include_directories(mrlc_component PUBLIC include)
target_link_libraries(mrlc_component PUBLIC mrlc_config CLI11::CLI11 spdlog::spdlog PRIVATE mrlc_warnings)
