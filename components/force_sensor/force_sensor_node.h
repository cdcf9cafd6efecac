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
// (mrlc_force_sensor) and the replayed readings (mrlc_force_replay) share everything else: ForceSensorPorts
// (force_sensor_node.cc) is that part, ForceSensorNode<NoiseModel> only binds it to its kernel.
#pragma once

#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "mrlc/component.h"
#include "mrlc/dds/node.h"
#include "mrlc/dds/trace.h"
#include "mrlc/kernels/force_sensor_kernel.h"
#include "mrlc/sample_checks.h"

namespace mrlc {

/// What the force sensor does whatever its noise: its ports, the checks of a plant_trace chunk, and the
/// force and force_trace samples of the steps its kernel measured.
class ForceSensorPorts {
 public:
  /// The kernel behind the ports: ForceSensorKernel<NoiseModel>, seen without its noise model.
  class Kernel {
   public:
    virtual ForceSensorRefusal measure(int trial, int first, const Vec3* f_true, int count, Vec3* f_hat) = 0;
    virtual const std::string& integrity_error() const = 0;
    virtual int next_step() const = 0;

   protected:
    ~Kernel() = default;
  };

  /// The task's N (where the last chunk of a trial ends) and the plant's bounds come from the configuration.
  ForceSensorPorts(Kernel& kernel, const Config& config, dds::Node& node);

  bool wait_for_peers();

  /// The common main of every force-sensor executable, once its node is built: waits for the peers, then
  /// for the stop, flushes and logs the counts. The exit status.
  int serve();

 private:
  void on_plant_trace(const msg::PlantTrace& chunk);

  Kernel& kernel_;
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

template <class NoiseModel>
class ForceSensorNode final : private ForceSensorPorts::Kernel {
 public:
  ForceSensorNode(NoiseModel noise, const Config& config, dds::Node& node)
      : kernel_(std::move(noise), config.task.steps), ports_(*this, config, node) {}

  bool wait_for_peers() { return ports_.wait_for_peers(); }

  /// The main of a force-sensor executable with this noise.
  static int run(const component::Options& options, const Config& config, NoiseModel noise) {
    return dds::run_role(options, [&](dds::Node& node) {
      ForceSensorNode sensor(NoiseModel(noise), config, node);  // a copy: a new attempt starts afresh
      return sensor.ports_.serve();
    });
  }

 private:
  ForceSensorRefusal measure(int trial, int first, const Vec3* f_true, int count, Vec3* f_hat) override {
    return kernel_.measure(trial, first, f_true, count, f_hat);
  }
  const std::string& integrity_error() const override { return kernel_.integrity_error(); }
  int next_step() const override { return kernel_.next_step(); }

  ForceSensorKernel<NoiseModel> kernel_;
  ForceSensorPorts ports_;  // after kernel_: its reader may call the kernel as soon as it exists
};

}  // namespace mrlc
