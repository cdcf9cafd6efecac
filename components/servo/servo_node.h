// mrlc_servo: the servo law (44), PD plus the learned feedforward m_k of the current trial.
//
// Topics of robot r:
//   reads   mrlc/robot<r>/joint_state   JointState          lockstep     x_hat(j)        <- plant
//           mrlc/robot<r>/feedforward   FeedforwardProfile  feedforward  m_k, N x 3      <- learner (transient local)
//   writes  mrlc/robot<r>/servo_command ServoCommand        lockstep     u(j), m_k(j)    -> plant (which traces them)
// The command is computed and written inside the joint-state callback: one DDS hop back to the plant.
// Joint states of a trial whose profile has not arrived yet wait for it, in order (the two topics are not
// ordered with respect to each other).
//
// The DDS adapter of the servo kernel (mrlc/kernels/servo_kernel.h); main.cc runs it (dds::run_role).
#pragma once

#include <cstdint>
#include <mutex>
#include <vector>

#include "mrlc/dds/node.h"
#include "mrlc/kernels/servo_kernel.h"
#include "mrlc/sample_checks.h"

namespace mrlc {

class ServoNode {
 public:
  ServoNode(const Config& config, dds::Node& node);

  /// At a stop: lets the plant receive the last commands (dds::flush_at_stop).
  void flush();

  bool wait_for_peers();

  /// Joint states that took over half a period to arrive (realtime mode; dds::SlowDeliveries).
  std::uint64_t slow_deliveries() const { return slow_deliveries_.count(); }

 private:
  void on_profile(const msg::FeedforwardProfile& profile);

  void on_joint_state(const msg::JointState& state);

  /// u(j) for x_hat(j) under the profile of its trial, written to the plant.
  void respond(const msg::JointState& state);

  const int steps_;
  const SampleChecks checks_;
  dds::SlowDeliveries slow_deliveries_;
  dds::Node& node_;
  ServoKernel kernel_;  // the servo law (44) on m_k: the step code of the in-process run
  std::mutex mutex_;
  FeedforwardProfile incoming_;           // a received profile, used only once checked
  std::vector<msg::JointState> pending_;  // capacity N + 1, reserved once
  msg::ServoCommand command_;
  dds::Writer<msg::ServoCommandPubSubType> command_writer_;
  dds::Reader<msg::JointStatePubSubType> joint_state_reader_;
  dds::Reader<msg::FeedforwardProfilePubSubType> profile_reader_;
};

}  // namespace mrlc
