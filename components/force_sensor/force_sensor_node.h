// The force-sensor role: turns the true contact force of each plant state into a measured force.
//
// Topics of robot r:
//   reads   mrlc/robot<r>/plant_state  PlantState        lockstep  true f(j)    <- plant
//   writes  mrlc/robot<r>/force        ForceMeasurement  lockstep  f_hat(j)     -> any tool that listens
//           mrlc/robot<r>/force_trace  ForceTrace        trace     128 f_hat    -> learner, logger
// A sensor of one's own publishes both: the learner and the logger read the trace (mrlc/dds/trace.h), whole
// trials in chunks of 128 steps, each chunk written with its last step.
// The noise itself is a template parameter, so that the configured chain (mrlc_force_sensor) and the
// replayed trace (mrlc_force_replay) share everything else. A NoiseModel has
//   void start_trial(int k);  Vec3 measure(const Vec3& f_true, int k, int j);
#pragma once

#include <spdlog/spdlog.h>

#include <mutex>
#include <utility>

#include "mrlc/component.h"
#include "mrlc/dds/convert.h"
#include "mrlc/dds/node.h"
#include "mrlc/dds/trace.h"

namespace mrlc {

template <class NoiseModel>
class ForceSensorNode {
 public:
  /// steps: N of the task, where the last chunk of a trial ends.
  ForceSensorNode(NoiseModel noise, int steps, dds::Node& node)
      : noise_(std::move(noise)),
        steps_(steps),
        node_(node),
        force_writer_(node.writer<msg::ForceMeasurementPubSubType>(dds::topics::kForce)),
        trace_writer_(node.writer<msg::ForceTracePubSubType>(dds::topics::kForceTrace)),
        plant_state_reader_(node.reader<msg::PlantStatePubSubType>(
            dds::topics::kPlantState, [this](const msg::PlantState& s, const auto&) { on_plant_state(s); })) {}

  bool wait_for_peers() {
    // force_trace: learner and logger (force has no required reader).
    return node_.wait_for_peers({{&trace_writer_, 2}, {&plant_state_reader_, 1}});
  }

  /// The common main of every force-sensor executable.
  static int run(const component::Options& options, int steps, NoiseModel noise) {
    try {
      dds::Node node(options);
      ForceSensorNode sensor(std::move(noise), steps, node);
      if (!sensor.wait_for_peers()) return 0;
      component::wait_until_stopped();
      sensor.trace_writer_.wait_for_acknowledgments(dds::kStopFlush);
      spdlog::info("stopped: {} forces published, {} rejected", node.counters().published.load(),
                   node.counters().rejected.load());
      return 0;
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return 1;
    }
  }

 private:
  void on_plant_state(const msg::PlantState& state) {
    std::lock_guard<std::mutex> lock(mutex_);
    node_.counters().received++;
    const int k = static_cast<int>(state.trial()), j = static_cast<int>(state.step());
    if (state.robot_id() != node_.robot_id()) return node_.reject("plant state of another robot");
    if (j == 0) {  // a new trial: restart the noise streams
      trial_ = k;
      next_step_ = 0;
      noise_.start_trial(k);
    }
    if (k != trial_ || j != next_step_ || j > steps_) return node_.reject("plant state out of order");
    ++next_step_;
    const Vec3 measured = noise_.measure(dds::to_vec3(state.f()), k, j);
    dds::stamp(force_, node_.robot_id(), state.trial(), state.step());
    dds::from_vec3(measured, force_.force());
    force_writer_.write(force_);
    node_.counters().published++;
    if (j % dds::kTraceChunkSteps == 0) dds::start_chunk(trace_, node_.robot_id(), state.trial(), state.step());
    dds::append_force(trace_, measured);
    if ((j + 1) % dds::kTraceChunkSteps == 0 || j == steps_) {
      trace_writer_.write(trace_);
      node_.counters().published++;
    }
    node_.counters().trial = state.trial();
    node_.counters().step = state.step();
  }

  NoiseModel noise_;
  const int steps_;
  dds::Node& node_;
  std::mutex mutex_;
  int trial_ = -1;
  int next_step_ = 0;
  msg::ForceMeasurement force_;
  msg::ForceTrace trace_;  // the chunk being filled
  dds::Writer<msg::ForceMeasurementPubSubType> force_writer_;
  dds::Writer<msg::ForceTracePubSubType> trace_writer_;
  dds::Reader<msg::PlantStatePubSubType> plant_state_reader_;
};

}  // namespace mrlc
