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

#include <spdlog/spdlog.h>

#include <atomic>
#include <map>
#include <mutex>
#include <vector>

#include "mrlc/component.h"
#include "mrlc/dds/convert.h"
#include "mrlc/dds/node.h"
#include "mrlc/kernels/servo_kernel.h"
#include "mrlc/sample_checks.h"

namespace mrlc {

class ServoNode {
 public:
  ServoNode(const Config& config, dds::Node& node)
      : steps_(config.task.steps),
        checks_(config.plant),
        slow_deliveries_(config.timing, "joint state"),
        node_(node),
        kernel_(config),
        command_writer_(node.writer<msg::ServoCommandPubSubType>(
            dds::topics::kServoCommand, dds::command_deadline<dds::fdds::DataWriterQos>(config.timing))),
        joint_state_reader_(node.reader<msg::JointStatePubSubType>(dds::topics::kJointState,
                                                                   [this](const msg::JointState& s, const auto& info) {
                                                                     slow_deliveries_.note(s, info);
                                                                     on_joint_state(s);
                                                                   })),
        profile_reader_(node.reader<msg::FeedforwardProfilePubSubType>(
            dds::topics::kFeedforward, [this](const msg::FeedforwardProfile& p, const auto&) { on_profile(p); })) {
    incoming_.reserve(static_cast<std::size_t>(steps_));
    command_.robot_id(node.robot_id());
    pending_.reserve(static_cast<std::size_t>(steps_) + 1);
  }

  /// At a stop: lets the plant receive the last commands (dds::flush_at_stop).
  void flush() { dds::flush_at_stop(command_writer_); }

  bool wait_for_peers() {
    // servo_command: the plant.
    return node_.wait_for_peers({&command_writer_, &joint_state_reader_, &profile_reader_});
  }

 private:
  void on_profile(const msg::FeedforwardProfile& profile) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (profile.robot_id() != node_.robot_id() || dds::profile_steps(profile) != steps_) {
      node_.reject("feedforward profile of another robot or of the wrong length");
      return;
    }
    dds::to_profile(profile, incoming_);
    if (const char* why = checks_.profile(incoming_)) return node_.reject(why);
    kernel_.take_profile(static_cast<int>(profile.trial()), incoming_);
    for (const msg::JointState& state : pending_)
      if (static_cast<int>(state.trial()) == kernel_.profile_trial()) respond(state);
    pending_.clear();
  }

 public:
  std::uint64_t slow_deliveries() const { return slow_deliveries_.count(); }

 private:
  void on_joint_state(const msg::JointState& state) {
    std::lock_guard<std::mutex> lock(mutex_);
    node_.counters().received++;
    if (state.robot_id() != node_.robot_id()) return node_.reject("joint state of another robot");
    if (const char* why = checks_.measured_state(dds::to_state(state))) return node_.reject(why);
    if (static_cast<int>(state.step()) >= steps_) return;  // x_hat(N) closes the trial; no command for it
    if (static_cast<int>(state.trial()) != kernel_.profile_trial()) {
      // Its profile is on its way. In lockstep one state waits; in realtime the plant goes on ticking.
      if (pending_.size() < pending_.capacity())
        pending_.push_back(state);
      else
        node_.reject("joint state waiting for its feedforward profile: queue full");
      return;
    }
    respond(state);
  }

  void respond(const msg::JointState& state) {
    const ServoOutput out = kernel_.command(static_cast<int>(state.step()), dds::to_state(state));
    dds::stamp(command_, node_.robot_id(), state.trial(), state.step());
    dds::from_vec3(out.command, command_.command());
    dds::from_vec3(out.feedforward, command_.feedforward());
    node_.publish_required(command_writer_, command_);  // the plant waits on it
    node_.set_state(msg::COMPONENT_RUNNING);
    node_.counters().published++;
    node_.counters().trial = state.trial();
    node_.counters().step = state.step();
  }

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
