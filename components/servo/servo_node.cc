// servo_node.cc -- see servo_node.h.
#include "servo_node.h"

#include "mrlc/dds/convert.h"

namespace mrlc {

ServoNode::ServoNode(const Config& config, dds::Node& node)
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

void ServoNode::flush() { dds::flush_at_stop(command_writer_); }

bool ServoNode::wait_for_peers() {
  // servo_command: the plant.
  return node_.wait_for_peers({&command_writer_, &joint_state_reader_, &profile_reader_});
}

void ServoNode::on_profile(const msg::FeedforwardProfile& profile) {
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

void ServoNode::on_joint_state(const msg::JointState& state) {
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

void ServoNode::respond(const msg::JointState& state) {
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

}  // namespace mrlc
