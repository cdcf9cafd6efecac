// force_sensor_node.cc -- see force_sensor_node.h.
#include "force_sensor_node.h"

#include <spdlog/spdlog.h>

#include "mrlc/dds/convert.h"
#include "mrlc/dds/trace.h"

namespace mrlc {

ForceSensorPorts::ForceSensorPorts(Kernel& kernel, const Config& config, dds::Node& node)
    : kernel_(kernel),
      steps_(config.task.steps),
      checks_(config.plant),
      node_(node),
      force_writer_(node.writer<msg::ForceMeasurementPubSubType>(dds::topics::kForce)),
      trace_writer_(node.writer<msg::ForceTracePubSubType>(dds::topics::kForceTrace)),
      plant_trace_reader_(node.reader<msg::PlantTracePubSubType>(
          dds::topics::kPlantTrace, [this](const msg::PlantTrace& c, const auto&) { on_plant_trace(c); })) {}

bool ForceSensorPorts::wait_for_peers() {
  // force_trace: learner and logger (force has no required reader).
  return node_.wait_for_peers({&trace_writer_, &plant_trace_reader_});
}

int ForceSensorPorts::serve() {
  if (!wait_for_peers()) return 0;
  component::wait_until_stopped();
  dds::flush_at_stop(trace_writer_, force_writer_);
  spdlog::info("stopped: {} forces published, {} rejected", node_.counters().published.load(),
               node_.counters().rejected.load());
  return 0;
}

void ForceSensorPorts::on_plant_trace(const msg::PlantTrace& chunk) {
  std::lock_guard<std::mutex> lock(mutex_);
  node_.counters().received++;
  if (const char* why = dds::chunk_error(chunk, node_.robot_id(), steps_, checks_)) return node_.reject(why);
  const int k = static_cast<int>(chunk.trial()), first = static_cast<int>(chunk.step());
  const int states = dds::chunk_states(first, steps_);
  for (int r = 0; r < states; ++r) f_true_[static_cast<std::size_t>(r)] = dds::true_force(chunk, r);
  if (const ForceSensorRefusal why = kernel_.measure(k, first, f_true_.data(), states, f_hat_.data());
      why != ForceSensorRefusal::kNone) {
    node_.reject(to_string(why));
    // Nothing more is measured, and the role stops with the reason (exit 1).
    if (why == ForceSensorRefusal::kIntegrityError && !node_.failed())
      node_.fail("integrity error: plant_trace: " + kernel_.integrity_error() +
                 " (two writers of one topic: stopping, nothing more is measured)");
    return;
  }
  dds::start_chunk(trace_, node_.robot_id(), chunk.trial(), chunk.step());
  for (int r = 0; r < states; ++r) {
    const Vec3& measured = f_hat_[static_cast<std::size_t>(r)];
    dds::stamp(force_, node_.robot_id(), chunk.trial(), static_cast<std::uint32_t>(first + r));
    dds::from_vec3(measured, force_.force());
    (void)node_.publish(force_writer_, force_);  // a tap for tools: counted if refused
    dds::append_force(trace_, measured);
  }
  node_.publish_required(trace_writer_, trace_);  // the learner and the logger wait on it
  node_.set_state(msg::COMPONENT_RUNNING);
  node_.counters().published += static_cast<std::uint64_t>(states) + 1;
  node_.counters().trial = chunk.trial();
  node_.counters().step = static_cast<std::uint32_t>(kernel_.next_step() - 1);
}

}  // namespace mrlc
