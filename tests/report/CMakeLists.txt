# deploy/report: figures and report page of a small run (needs python3-matplotlib, installed by deploy/test).
add_test(NAME report.figures
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:mrlc_inprocess> ${PROJECT_SOURCE_DIR})
set_tests_properties(report.figures PROPERTIES TIMEOUT 300)

# deploy/study: sweeps, the rho table and the baselines of a small study.
add_test(NAME report.study
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_test.sh $<TARGET_FILE:mrlc_inprocess> ${PROJECT_SOURCE_DIR})
set_tests_properties(report.study PROPERTIES TIMEOUT 300)
