include(GoogleTest)

# The unit tests: gtest executables that need no DDS traffic, no network and no other program of the project.
# mrlc_unit_test() registers one with the label "unit" (ctest -L unit) and adds it to the target
# mrlc_unit_tests, which builds them all: deploy/test runs them again under the sanitizers (MRLC_SANITIZE).
add_custom_target(mrlc_unit_tests)
function(mrlc_unit_test target)
  cmake_parse_arguments(ARG "" "" "PROPERTIES" ${ARGN})
  add_dependencies(mrlc_unit_tests ${target})
  gtest_discover_tests(${target} ${ARG_UNPARSED_ARGUMENTS} PROPERTIES LABELS unit ${ARG_PROPERTIES})
endfunction()

# Unit tests of the mathematics: physical identities and closed forms, with named tolerances.
add_executable(core_tests
  core/analysis_test.cc
  core/experiment_test.cc
  core/kernels_test.cc
  core/learning_test.cc
  core/measurement_test.cc
  core/model_based_test.cc
  core/plant_test.cc
  core/reference_model_test.cc
  core/logger_kernel_test.cc
  core/reference_trajectory_test.cc
  core/run_files_test.cc
  core/sample_checks_test.cc
  core/trial_assembly_test.cc
)
target_link_libraries(core_tests PRIVATE mrlc_core mrlc_config mrlc_run_files GTest::gtest_main mrlc_warnings)
target_compile_definitions(core_tests PRIVATE MRLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mrlc_unit_test(core_tests DISCOVERY_TIMEOUT 30)

# Configuration loading and validation.
add_executable(config_tests config/config_loader_test.cc)
target_link_libraries(config_tests PRIVATE mrlc_config GTest::gtest_main mrlc_warnings)
target_compile_definitions(config_tests PRIVATE MRLC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mrlc_unit_test(config_tests)
# Configuration fuzzing: several hundred mutations of the robot file through mrlc_inprocess --check, each
# under a memory and a CPU cap; only exit 2, or 0/1 with a message, is acceptable (~40 s of CPU).
add_test(NAME config.fuzz
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/config/fuzz_test.py $<TARGET_FILE:mrlc_inprocess> ${PROJECT_SOURCE_DIR})
set_tests_properties(config.fuzz PROPERTIES TIMEOUT 400)

# Every C++ file of the project (git's list) formatted as .clang-format says: a diff fails (clang-format's
# report names the file and line; `clang-format -i FILE` fixes it).
find_program(MRLC_CLANG_FORMAT clang-format REQUIRED)
add_test(NAME format.clang
         COMMAND bash -c "git -C '${PROJECT_SOURCE_DIR}' ls-files -z '*.cc' '*.h' | (cd '${PROJECT_SOURCE_DIR}' && xargs -0 '${MRLC_CLANG_FORMAT}' --dry-run --Werror)")

# The mutation check's list follows the code: every mutant's text is in its file exactly once (the check
# itself, tests/mutation/run, is not part of ctest: it takes long).
add_test(NAME mutation.list COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/mutation/run --list)

# The components' shared lifecycle: realtime helpers.
add_executable(component_tests common/keep_cpus_awake_test.cc)
target_link_libraries(component_tests PRIVATE mrlc_component GTest::gtest_main mrlc_warnings)
mrlc_unit_test(component_tests)

# The command line of the in-process runner: exit statuses, messages, run directory contents.
add_test(NAME cli.inprocess
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/inprocess_cli_test.sh $<TARGET_FILE:mrlc_inprocess> ${PROJECT_SOURCE_DIR})
# mrlc_bench_inprocess --out: bench_inprocess.json's members, and figures that read back exactly.
add_test(NAME cli.bench_inprocess
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_inprocess_test.sh $<TARGET_FILE:mrlc_bench_inprocess> ${PROJECT_SOURCE_DIR})
add_subdirectory(launcher)
add_subdirectory(dds)
add_subdirectory(security)
# The role adapters' tests share common/adapter_test.h: the test domain, peers and strangers, sample queues.
add_library(mrlc_adapter_test INTERFACE)
target_include_directories(mrlc_adapter_test INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/common")
target_link_libraries(mrlc_adapter_test INTERFACE mrlc_dds)
# A recorded run's readings played by mrlc_force_replay --recording (unit tests), and the force sensor's
# adapter (force_sensor_node.*, domain 206): its kernel's forces for two noise sources, rejected chunks.
add_subdirectory(force_sensor)
# The role adapters, each driven over a private domain in one process: the plant's (domain 173).
add_subdirectory(plant)
# The servo's adapter (domain 205): its kernel's commands, a state waiting for its profile, rejected inputs.
add_subdirectory(servo)
# The learner's adapter (domain 207): START, forged or incomplete traces rejected, its kernel's next profile.
add_subdirectory(learner)
# The logger's adapter (domain 208): its kernel's files byte for byte, rejected samples, the final metadata.
add_subdirectory(logger)
# The MuJoCo engine against the analytic one, in one process (unit tests).
add_subdirectory(mujoco)

# End to end: the five real processes over Fast DDS, each case on its own private domain, one at a time
# (five processes each on a 2-core machine).
set(mrlc_e2e_domain 181)
foreach(case equals swap shutdown dead resume realtime)
  add_test(NAME e2e.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/distributed_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                   ${PROJECT_SOURCE_DIR} ${case} ${mrlc_e2e_domain})
  set_tests_properties(e2e.${case} PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
  math(EXPR mrlc_e2e_domain "${mrlc_e2e_domain} + 1")
endforeach()
# The MuJoCo plant over DDS (domain 209): each contact mode gives the in-process run with the same engine.
add_test(NAME e2e.mujoco
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/distributed_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                 ${PROJECT_SOURCE_DIR} mujoco 209)
set_tests_properties(e2e.mujoco PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
# The model-based law over DDS (domain 229): the learner's update gives the in-process result.
add_test(NAME e2e.model_based
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/distributed_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                 ${PROJECT_SOURCE_DIR} model_based 229)
set_tests_properties(e2e.model_based PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
# Discovery without multicast, and several hosts as network namespaces (root: ip netns, nftables), domains 187-189.
foreach(case server stock control)
  add_test(NAME e2e.discovery.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/discovery_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                   ${PROJECT_SOURCE_DIR} ${case} 187)
  set_tests_properties(e2e.discovery.${case} PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
endforeach()
foreach(case_domain multicast:188 server:189 loss:188 secured:164 isolation:165)
  string(REPLACE ":" ";" case_domain "${case_domain}")
  list(GET case_domain 0 case)
  list(GET case_domain 1 domain)
  add_test(NAME e2e.hosts.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/hosts_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                   ${PROJECT_SOURCE_DIR} ${case} ${domain})
  set_tests_properties(e2e.hosts.${case} PROPERTIES RUN_SERIAL TRUE TIMEOUT 900)
endforeach()
# Four robots at once on one domain, 20 processes (domain 180).
add_test(NAME e2e.robots
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/robots_test.sh $<TARGET_FILE_DIR:mrlc_launch> ${PROJECT_SOURCE_DIR} 180)
set_tests_properties(e2e.robots PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
# A stranger forging samples on every lockstep topic of an unsecured run never drives it (domains 176-178).
add_subdirectory(intruder)
set(mrlc_e2e_domain 176)
foreach(case before during announce)
  add_test(NAME e2e.intrusion.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/intrusion_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                   ${PROJECT_SOURCE_DIR} ${case} ${mrlc_e2e_domain})
  set_tests_properties(e2e.intrusion.${case} PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
  math(EXPR mrlc_e2e_domain "${mrlc_e2e_domain} + 1")
endforeach()
# A forger with this launch's token that announces a role owning none of the topics it forges (domain 167).
add_test(NAME e2e.intrusion.role
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/intrusion_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                 ${PROJECT_SOURCE_DIR} role 167)
set_tests_properties(e2e.intrusion.role PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
# A stranger that reads and leaves mid-run (SIGKILL) does not delay the end (issue 21, D2; domain 168).
add_test(NAME e2e.intrusion.leaver
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/intrusion_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                 ${PROJECT_SOURCE_DIR} leaver 168)
set_tests_properties(e2e.intrusion.leaver PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
# The stranger of another vendor: the Cyclone DDS forger (tests/interop/cyclone_forger.c).
add_test(NAME e2e.intrusion.cyclone
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/intrusion_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                 ${PROJECT_SOURCE_DIR} cyclone 179 $<TARGET_FILE:mrlc_cyclone_forger>)
set_tests_properties(e2e.intrusion.cyclone PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
# No bad value gets in: NaN from a participant that passes the peer check is rejected by every role (166).
add_test(NAME e2e.integrity.nan
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/integrity_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                 ${PROJECT_SOURCE_DIR} nan 166)
set_tests_properties(e2e.integrity.nan PROPERTIES RUN_SERIAL TRUE TIMEOUT 400)
# Two different chunks for the same steps (a forged identity writing in-range values): an integrity error (225).
add_test(NAME e2e.integrity.conflict
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/integrity_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                 ${PROJECT_SOURCE_DIR} conflict 225)
set_tests_properties(e2e.integrity.conflict PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
# A forged plant_trace chunk of another trial: the force sensor's integrity error, not a stall (227).
add_test(NAME e2e.integrity.plant
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/integrity_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                 ${PROJECT_SOURCE_DIR} plant 227)
set_tests_properties(e2e.integrity.plant PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
# No trial is lost (domains 222-224): a role SIGKILLed at 20 random moments and resumed, each role paused 10 s,
# the run directory's filesystem full mid-run and resumed after it grows (root: a tmpfs; else skipped).
set(mrlc_e2e_domain 222)
foreach(case kill pause disk)
  add_test(NAME e2e.recovery.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/recovery_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                   ${PROJECT_SOURCE_DIR} ${case} ${mrlc_e2e_domain})
  set_tests_properties(e2e.recovery.${case} PROPERTIES RUN_SERIAL TRUE TIMEOUT 600 SKIP_RETURN_CODE 77)
  math(EXPR mrlc_e2e_domain "${mrlc_e2e_domain} + 1")
endforeach()
# DDS Security end to end: a keystore, the secured run, strangers, other identities, a capture (160-163).
set(mrlc_e2e_domain 160)
foreach(case equals strangers roles capture)
  add_test(NAME e2e.secured.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/secured_test.sh $<TARGET_FILE_DIR:mrlc_launch>
                   ${PROJECT_SOURCE_DIR} ${case} ${mrlc_e2e_domain})
  set_tests_properties(e2e.secured.${case} PROPERTIES RUN_SERIAL TRUE TIMEOUT 400 SKIP_RETURN_CODE 77)
  math(EXPR mrlc_e2e_domain "${mrlc_e2e_domain} + 1")
endforeach()
add_subdirectory(report)
add_subdirectory(topic_tool)
add_subdirectory(interop)
add_subdirectory(mcap)
# mrlc_topic serve read by Foxglove's own WebSocket client under Node (the npm packages of tests/mcap).
add_subdirectory(foxglove)
# The Debian package: lintian, its contents, its programs run without the checkout (domain 213).
add_subdirectory(package)
