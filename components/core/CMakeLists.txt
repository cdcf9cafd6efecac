# The MRLC mathematics: plain C++ over Eigen, no DDS, no I/O in the per-step path.
add_library(mrlc_core
  src/analysis.cc
  src/contact.cc
  src/disturbance.cc
  src/experiment.cc
  src/kernels/learner_kernel.cc
  src/kernels/plant_kernel.cc
  src/kernels/logger_kernel.cc
  src/kernels/servo_kernel.cc
  src/learner_model.cc
  src/learning.cc
  src/lifted_system.cc
  src/measurement.cc
  src/model_based_law.cc
  src/plant.cc
  src/reference_model.cc
  src/reference_trajectory.cc
  src/sample_checks.cc
  src/scara.cc
  src/trial_assembly.cc
)
target_include_directories(mrlc_core PUBLIC include)
target_link_libraries(mrlc_core PUBLIC Eigen3::Eigen PRIVATE mrlc_warnings)
