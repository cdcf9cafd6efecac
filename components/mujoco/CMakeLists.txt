# The MuJoCo engine behind the plant's engine contract (physics_engine.h): the TT3000 as MJCF, MuJoCo's RK4.
find_package(mujoco REQUIRED)   # Debian's libmujoco-dev 2.2.2: target mujoco::mujoco
# Debian's mujocoTargets.cmake names /usr/include/libqhull_r/ (of libqhull-dev, which the package does not
# depend on, and which MuJoCo's public headers do not include): CMake refuses a missing directory, so keep
# the ones that exist.
get_target_property(mrlc_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(mrlc_mujoco_existing)
foreach(dir IN LISTS mrlc_mujoco_includes)
  if(EXISTS "${dir}")
    list(APPEND mrlc_mujoco_existing "${dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${mrlc_mujoco_existing}")
# Global, so that tests/mujoco links it too (it reads the mjModel the engine exposes).
set_target_properties(mujoco::mujoco PROPERTIES IMPORTED_GLOBAL TRUE)
add_library(mrlc_mujoco src/mjcf.cc src/mujoco_engine.cc)
target_include_directories(mrlc_mujoco PUBLIC include)
target_link_libraries(mrlc_mujoco PUBLIC mrlc_core PRIVATE mujoco::mujoco mrlc_warnings)

# mrlc_bench_engines: the step cost of one control period, analytic engine against MuJoCo (no timed test).
add_executable(mrlc_bench_engines bench_main.cc)
target_link_libraries(mrlc_bench_engines PRIVATE mrlc_mujoco mrlc_core mrlc_config CLI11::CLI11
                                                 nlohmann_json::nlohmann_json mrlc_warnings)
