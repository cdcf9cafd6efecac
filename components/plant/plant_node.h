// mrlc_plant: the simulated SCARA arm, its surface and its encoders. It owns simulated time.
//
// Topics of robot r (QoS profiles in config/dds_profiles.xml):
//   writes  mrlc/robot<r>/joint_state   JointState   lockstep   encoder measurement x_hat(j)   -> servo
//           mrlc/robot<r>/plant_state   PlantState   lockstep   true x(j), f(j)               -> any tool that listens
//           mrlc/robot<r>/plant_trace   PlantTrace   trace      128 steps of x_hat, x, f, u, m  -> force_sensor,
//                                                                                               learner, logger
//   reads   mrlc/robot<r>/servo_command ServoCommand lockstep   u(j)                          <- servo
//           mrlc/robot<r>/trial_control TrialControl control    START(k)                      <- learner
// Lockstep: START(k) resets the arm to x^0 + sigma_k (7) with the surface of trial k and publishes step 0;
// the command of step j advances the arm one period Delta and publishes step j + 1, until N. A command
// for any other trial or step is rejected and counted, never applied. What was published and applied is
// also collected into chunks of 128 steps (mrlc/dds/trace.h), written after the state that follows them.
// Realtime mode (timing.mode: realtime): the steps advance on the wall clock at timing.realtime_rate_Hz
// instead; a command that has not arrived by its step's tick is replaced by the last one (held), counted
// in PlantState.deadline_misses, flagged in plant_trace and logged; the servo_command topic then carries a
// DDS deadline of about 1.5 periods (dds::command_deadline), and the end of each trial logs Fast DDS's own count of
// missed deadlines beside ours. With timing.realtime_priority > 0 the plant runs under SCHED_FIFO, with
// timing.keep_cpus_awake it keeps its CPUs from halting (component::KeepCpusAwake).
// The step period (from one state going out to the next: the whole cost of a lockstep step) and the command
// latency (from a state going out to its command coming in: two DDS hops and the servo law) go, as median,
// p99 and max, to <run-dir>/plant_timing.yaml at exit.
//
// The DDS adapter of the plant kernel (mrlc/kernels/plant_kernel.h): it binds the kernel to these topics
// and adds what only a process has (realtime ticking, the timing report); main.cc runs it (dds::run_role).
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mrlc/component.h"
#include "mrlc/dds/node.h"
#include "mrlc/dds/trace.h"
#include "mrlc/kernels/plant_kernel.h"
#include "mrlc/sample_checks.h"

namespace mrlc {

class PlantNode {
 public:
  /// The plant of `config` over `engine` (make_physics_engine(config): the engine plant.engine names).
  PlantNode(const Config& config, dds::Node& node, std::unique_ptr<PhysicsEngine> engine);

  /// At a stop: lets the readers receive the last states and chunks (dds::flush_at_stop).
  void flush() { dds::flush_at_stop(joint_state_writer_, plant_state_writer_, trace_writer_); }

  bool wait_for_peers();

 private:
  void on_control(const msg::TrialControl& control);

  void on_command(const msg::ServoCommand& command);

  /// One period under the last command (held: the step's own command came late), then the next state.
  void advance(bool held = false);

  /// Fast DDS's count of requested-deadline misses on servo_command (realtime only; 0 in lockstep).
  std::uint32_t dds_deadline_misses() const {
    dds::fdds::RequestedDeadlineMissedStatus status;
    command_reader_.native()->get_requested_deadline_missed_status(status);
    return static_cast<std::uint32_t>(status.total_count);
  }

  /// End of a realtime trial: our count of held commands beside the DDS deadline QoS's. Called by the
  /// realtime thread without mutex_ held: Fast DDS takes the reader's lock, which on_command holds while it
  /// waits for mutex_. The DDS count can be one or two higher: its period also runs out while step 0 waits
  /// for the first command, and in the millisecond before this report.
  void report_trial_deadlines(int trial, std::uint32_t late, std::uint32_t dds_at_start);

 public:
  /// Realtime mode: ticks at the configured rate while a trial runs; returns when stop is requested.
  void run_realtime();

 private:
  /// Publishes the measured and the true state of step j. The servo waits on the first: it goes first.
  /// Then the trace: the chunk that ended with command j - 1, and at j = N the last one.
  void publish(int j);

  void write_trace();

 public:
  /// The step period and the command latency (median, p99, max), and in realtime mode the deadline counts,
  /// as YAML (yaml-cpp's emitter).
  std::string timing_report();

 private:
  const SampleChecks checks_;
  std::string failure_;  // under mutex_
  dds::Node& node_;
  std::mutex mutex_;
  PlantKernel kernel_;  // the arm, its encoders and fluctuation: the step code of the in-process run
  const bool realtime_;
  const double rate_Hz_;
  bool command_ready_ = false;
  std::uint32_t deadline_misses_ = 0;  // this trial
  bool report_pending_ = false;        // a realtime trial ended: report_trial_deadlines is due
  int finished_trial_ = 0;
  std::uint32_t finished_late_ = 0;
  std::uint64_t deadline_misses_total_ = 0;  // every trial, for plant_timing.yaml
  std::uint64_t dds_deadline_misses_total_ = 0;
  std::uint64_t overruns_ = 0;           // realtime ticks the plant woke too late for
  dds::SlowDeliveries slow_deliveries_;  // realtime: commands that took over half a period to come
  bool new_trial_ = false;
  using Clock = std::chrono::steady_clock;
  Clock::time_point published_at_{};
  std::vector<double> latency_us_;  // reserved once: the per-step path does not allocate
  std::vector<double> period_us_;   // x(j - 1) out to x(j) out, j > 0, within a trial
  msg::JointState joint_state_;
  msg::PlantState plant_state_;
  msg::PlantTrace trace_;  // the chunk being filled
  dds::Writer<msg::JointStatePubSubType> joint_state_writer_;
  dds::Writer<msg::PlantStatePubSubType> plant_state_writer_;
  dds::Writer<msg::PlantTracePubSubType> trace_writer_;
  dds::Reader<msg::ServoCommandPubSubType> command_reader_;
  dds::Reader<msg::TrialControlPubSubType> control_reader_;
};

}  // namespace mrlc
