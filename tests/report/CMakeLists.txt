# deploy/report: figures and report page of a small run (needs python3-matplotlib, installed by deploy/test).
add_test(NAME report.figures
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:mrlc_inprocess> ${PROJECT_SOURCE_DIR})
set_tests_properties(report.figures PROPERTIES TIMEOUT 300)

# deploy/study: sweeps, the rho table and the baselines of a small study.
add_test(NAME report.study
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_test.sh $<TARGET_FILE:mrlc_inprocess> ${PROJECT_SOURCE_DIR})
set_tests_properties(report.study PROPERTIES TIMEOUT 300)

# deploy/measured: the rows of the README's "Measured figures" table are what the in-process runs and checks
# give today (the real runs, 60 trials where the table says so; about 15 s): a row that differs fails, named.
add_test(NAME readme.measured
         COMMAND python3 ${PROJECT_SOURCE_DIR}/deploy/lib/report/measured.py --bin $<TARGET_FILE:mrlc_inprocess>
                 --src ${PROJECT_SOURCE_DIR} --check ${PROJECT_SOURCE_DIR}/README.md)
set_tests_properties(readme.measured PROPERTIES TIMEOUT 300)
