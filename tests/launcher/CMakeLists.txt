# mrlc_launch: the library (deployment file, command resolution, argv, output lines, launch.yaml, the
# supervisor on shell one-liners) and the program itself with fake roles (fake/role.sh).
add_executable(launcher_tests launcher_test.cc)
target_link_libraries(launcher_tests PRIVATE mrlc_launcher yaml-cpp GTest::gtest_main mrlc_warnings)
target_compile_definitions(launcher_tests PRIVATE MRLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mrlc_unit_test(launcher_tests PROPERTIES TIMEOUT 20)

foreach(case output terminal complete role_fails killed sigint ctrl_c launcher_killed sigint_twice ignore_term bad_deployment no_config
             arguments resolution out_refused busy shm_crash hosts discovery)
  add_test(NAME launcher.cli.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/launch_test.sh $<TARGET_FILE:mrlc_launch>
                   ${CMAKE_CURRENT_SOURCE_DIR}/fake/role.sh ${PROJECT_SOURCE_DIR}/config/seiko_tt3000.yaml ${case})
  set_tests_properties(launcher.cli.${case} PROPERTIES TIMEOUT 30)
endforeach()

# deploy/launch --robots N with a fake mrlc_launch: signals passed on by pid, once; the exit status.
foreach(case sigint ctrl_c status out_refused)
  add_test(NAME launcher.deploy_robots.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/robots_test.sh ${PROJECT_SOURCE_DIR} ${case})
  set_tests_properties(launcher.deploy_robots.${case} PROPERTIES TIMEOUT 30)
endforeach()

# The build step of the deploy/ commands (deploy/lib/setup.sh) with a fake cmake: one line, the rest in build.log.
add_test(NAME launcher.deploy_build.output
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build_output_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(launcher.deploy_build.output PROPERTIES TIMEOUT 30)
