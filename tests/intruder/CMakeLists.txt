# mrlc_intruder: a stranger with the project's types that forges samples during a run (intrusion_test.sh).
add_executable(mrlc_intruder intruder.cc)
target_link_libraries(mrlc_intruder PRIVATE mrlc_dds CLI11::CLI11 mrlc_warnings)
