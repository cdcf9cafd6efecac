# Configuration: YAML files and overrides -> a validated mrlc::Config (config.h, in the core), with the
# effective YAML of the run; the closest known key for a misspelt one.
add_library(mrlc_config src/closest_match.cc src/config_loader.cc src/validation_error.cc)
target_include_directories(mrlc_config PUBLIC include)
target_link_libraries(mrlc_config PUBLIC mrlc_core PRIVATE yaml-cpp mrlc_warnings)
