// The force-sensor role: turns the true contact force of each step into a measured force.
//
// Topics of robot r:
//   reads   mrlc/robot<r>/plant_trace  PlantTrace        trace     128 true f   <- plant
//   writes  mrlc/robot<r>/force        ForceMeasurement  lockstep  f_hat(j)     -> any tool that listens
//           mrlc/robot<r>/force_trace  ForceTrace        trace     128 f_hat    -> learner, logger
// The sensor works a chunk of 128 steps at a time (mrlc/dds/trace.h): nobody on the closed loop waits for
// the measured force (the servo law (44) does not use it; the learner needs whole trials), so reading the
// per-step plant_state would only add a third process woken every step, on the critical path's cores.
// Each chunk in gives one force_trace chunk out, of the same steps, and its steps one by one on `force`.
// A sensor of one's own does the same: the learner and the logger read force_trace.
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
  /// The task's N (where the last chunk of a trial ends) and the plant's bounds come from the configuration.
  ForceSensorNode(NoiseModel noise, const Config& config, dds::Node& node)
      : noise_(std::move(noise)),
        steps_(config.task.steps),
        checks_(config.plant),
        node_(node),
        force_writer_(node.writer<msg::ForceMeasurementPubSubType>(dds::topics::kForce)),
        trace_writer_(node.writer<msg::ForceTracePubSubType>(dds::topics::kForceTrace)),
        plant_trace_reader_(node.reader<msg::PlantTracePubSubType>(
            dds::topics::kPlantTrace, [this](const msg::PlantTrace& c, const auto&) { on_plant_trace(c); })) {}

  bool wait_for_peers() {
    // force_trace: learner and logger (force has no required reader).
    return node_.wait_for_peers({{&trace_writer_, 2}, {&plant_trace_reader_, 1}});
  }

  /// The common main of every force-sensor executable.
  static int run(const component::Options& options, const Config& config, NoiseModel noise) {
    return dds::run_role(options, [&](dds::Node& node) {
      ForceSensorNode sensor(NoiseModel(noise), config, node);  // a copy: a new attempt starts afresh
      if (!sensor.wait_for_peers()) return 0;
      component::wait_until_stopped();
      dds::flush_at_stop(sensor.trace_writer_, sensor.force_writer_);
      spdlog::info("stopped: {} forces published, {} rejected", node.counters().published.load(),
                   node.counters().rejected.load());
      return 0;
    });
  }

 private:
  void on_plant_trace(const msg::PlantTrace& chunk) {
    std::lock_guard<std::mutex> lock(mutex_);
    node_.counters().received++;
    if (const char* why = dds::chunk_error(chunk, node_.robot_id(), steps_, checks_)) return node_.reject(why);
    const int k = static_cast<int>(chunk.trial()), first = static_cast<int>(chunk.step());
    if (first == 0) {  // a new trial: restart the noise streams
      trial_ = k;
      next_step_ = 0;
      noise_.start_trial(k);
    }
    if (k != trial_ || first != next_step_) return node_.reject("plant trace chunk out of order");
    dds::start_chunk(trace_, node_.robot_id(), chunk.trial(), chunk.step());
    const int states = dds::chunk_states(first, steps_);
    for (int r = 0; r < states; ++r) {  // in step order: the noise streams are drawn as in the in-process run
      const int j = first + r;
      const Vec3 measured = noise_.measure(dds::true_force(chunk, r), k, j);
      dds::stamp(force_, node_.robot_id(), chunk.trial(), static_cast<std::uint32_t>(j));
      dds::from_vec3(measured, force_.force());
      (void)node_.publish(force_writer_, force_);  // a tap for tools: counted if refused
      dds::append_force(trace_, measured);
    }
    next_step_ = first + states;
    node_.publish_required(trace_writer_, trace_);  // the learner and the logger wait on it
    node_.set_state(msg::COMPONENT_RUNNING);
    node_.counters().published += static_cast<std::uint64_t>(states) + 1;
    node_.counters().trial = chunk.trial();
    node_.counters().step = static_cast<std::uint32_t>(next_step_ - 1);
  }

  NoiseModel noise_;
  const int steps_;
  const SampleChecks checks_;
  dds::Node& node_;
  std::mutex mutex_;
  int trial_ = -1;
  int next_step_ = 0;
  msg::ForceMeasurement force_;
  msg::ForceTrace trace_;  // the chunk being filled
  dds::Writer<msg::ForceMeasurementPubSubType> force_writer_;
  dds::Writer<msg::ForceTracePubSubType> trace_writer_;
  dds::Reader<msg::PlantTracePubSubType> plant_trace_reader_;
};

}  // namespace mrlc
