# The MuJoCo engine (components/mujoco): its model text, the cross-check against the analytic engine, energy,
# native contact, refusals, faults and the shared passive callback (unit tests: no DDS).
add_executable(mujoco_tests mujoco_engine_test.cc)
target_link_libraries(mujoco_tests PRIVATE mrlc_mujoco mrlc_physics_engines mrlc_config mujoco::mujoco GTest::gtest_main mrlc_warnings)
target_compile_definitions(mujoco_tests PRIVATE MRLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mrlc_unit_test(mujoco_tests TEST_PREFIX mujoco.)
# mrlc_bench_engines runs and writes its figures (one repeat; no time is asserted).
add_test(NAME mujoco.bench_engines
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench_engines_test.py $<TARGET_FILE:mrlc_bench_engines> ${PROJECT_SOURCE_DIR})
