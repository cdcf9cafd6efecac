cmake_minimum_required(VERSION 3.25)
project(mrlc VERSION 0.1.0 DESCRIPTION "Discrete-time Model Reference Learning Control over Fast DDS" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every executable in build/bin: the launcher finds the components beside itself.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# All from Debian 12 packages (deploy/lib/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)   # target nlohmann_json::nlohmann_json (header only)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)   # imported targets fastrtps, fastcdr (no namespace)

# IDL -> Fast DDS type support, generated at build time into the build tree (idl/cmake/fastddsgen.cmake).
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/idl/cmake")
include(fastddsgen)
# The Fast DDS XML profiles every component loads; $MRLC_DDS_PROFILES overrides at run time.
set(MRLC_DDS_PROFILES "${PROJECT_SOURCE_DIR}/config/dds_profiles.xml" CACHE FILEPATH "Fast DDS XML profiles")

# Strict warnings for the project's own code (generated code gets its own, laxer target). No
# -Wnull-dereference: GCC 12 reports false positives inside Eigen's allocator at -O3.
add_library(mrlc_warnings INTERFACE)
target_compile_options(mrlc_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
  -Woverloaded-virtual -Wformat=2 -Wimplicit-fallthrough -Werror)

# AddressSanitizer and UndefinedBehaviorSanitizer for every target (deploy/test builds the unit tests so in a
# second tree, build-sanitize): a report ends the process with a non-zero status, undefined behaviour included.
# _GLIBCXX_ASSERTIONS adds the bounds checks of the standard containers that ASan cannot see (an index past
# size() but within capacity()).
option(MRLC_SANITIZE "Compile and link with -fsanitize=address,undefined" OFF)
if(MRLC_SANITIZE)
  set(mrlc_sanitize_flags -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_options(${mrlc_sanitize_flags})
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
  add_link_options(${mrlc_sanitize_flags})
endif()

add_subdirectory(idl)
add_subdirectory(components)
# The Debian package: install rules and CPack settings (deploy/package).
add_subdirectory(packaging)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
