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
// The DDS adapter of the force-sensor kernel (mrlc/kernels/force_sensor_kernel.h, the code the in-process run
// calls a step at a time). The noise is a template parameter, so that the configured chain
// (mrlc_force_sensor) and the replayed trace (mrlc_force_replay) share everything else.
#pragma once

#include <spdlog/spdlog.h>

#include <mutex>
#include <utility>
#include <vector>

#include "mrlc/component.h"
#include "mrlc/dds/convert.h"
#include "mrlc/dds/node.h"
#include "mrlc/dds/trace.h"
#include "mrlc/kernels/force_sensor_kernel.h"

namespace mrlc {

template <class NoiseModel>
class ForceSensorNode {
 public:
  /// The task's N (where the last chunk of a trial ends) and the plant's bounds come from the configuration.
  ForceSensorNode(NoiseModel noise, const Config& config, dds::Node& node)
      : kernel_(std::move(noise), config.task.steps),
        steps_(config.task.steps),
        checks_(config.plant),
        node_(node),
        force_writer_(node.writer<msg::ForceMeasurementPubSubType>(dds::topics::kForce)),
        trace_writer_(node.writer<msg::ForceTracePubSubType>(dds::topics::kForceTrace)),
        plant_trace_reader_(node.reader<msg::PlantTracePubSubType>(
            dds::topics::kPlantTrace, [this](const msg::PlantTrace& c, const auto&) { on_plant_trace(c); })) {}

  bool wait_for_peers() {
    // force_trace: learner and logger (force has no required reader).
    return node_.wait_for_peers({&trace_writer_, &plant_trace_reader_});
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

  ForceSensorKernel<NoiseModel> kernel_;
  const int steps_;
  const SampleChecks checks_;
  dds::Node& node_;
  std::mutex mutex_;
  std::vector<Vec3> f_true_ = std::vector<Vec3>(dds::kTraceChunkSteps), f_hat_ = f_true_;  // a chunk's, in and out
  msg::ForceMeasurement force_;
  msg::ForceTrace trace_;  // the chunk being filled
  dds::Writer<msg::ForceMeasurementPubSubType> force_writer_;
  dds::Writer<msg::ForceTracePubSubType> trace_writer_;
  dds::Reader<msg::PlantTracePubSubType> plant_trace_reader_;
};

}  // namespace mrlc
