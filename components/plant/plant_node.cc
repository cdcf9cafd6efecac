// plant_node.cc -- see plant_node.h.
#include "plant_node.h"

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <limits>
#include <thread>

#include "mrlc/dds/convert.h"
#include "mrlc/dds/trace.h"

namespace mrlc {

PlantNode::PlantNode(const Config& config, dds::Node& node, std::unique_ptr<PhysicsEngine> engine)
    : checks_(config.plant),
      node_(node),
      kernel_(config, std::move(engine)),
      realtime_(config.timing.mode == TimingConfig::Mode::kRealtime),
      rate_Hz_(config.timing.realtime_rate_Hz),
      slow_deliveries_(config.timing, "command"),
      joint_state_writer_(node.writer<msg::JointStatePubSubType>(dds::topics::kJointState)),
      plant_state_writer_(node.writer<msg::PlantStatePubSubType>(dds::topics::kPlantState)),
      trace_writer_(node.writer<msg::PlantTracePubSubType>(dds::topics::kPlantTrace)),
      command_reader_(node.reader<msg::ServoCommandPubSubType>(
          dds::topics::kServoCommand,
          [this](const msg::ServoCommand& c, const auto& info) {
            slow_deliveries_.note(c, info);
            on_command(c);
          },
          dds::command_deadline<dds::fdds::DataReaderQos>(config.timing))),
      control_reader_(node.reader<msg::TrialControlPubSubType>(
          dds::topics::kTrialControl, [this](const msg::TrialControl& c, const auto&) { on_control(c); })) {
  const auto steps = static_cast<std::size_t>(config.experiment.trials) * static_cast<std::size_t>(config.task.steps);
  latency_us_.reserve(steps);
  period_us_.reserve(steps);
}

bool PlantNode::wait_for_peers() {
  // plant_state has no required reader: a tap for tools.
  return node_.wait_for_peers({&joint_state_writer_, &trace_writer_, &command_reader_, &control_reader_});
}

void PlantNode::on_control(const msg::TrialControl& control) {
  if (control.robot_id() != node_.robot_id()) return node_.reject("trial control for another robot");
  if (control.command() != msg::TRIAL_START) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const PlantOutput& at = kernel_.output();
  if (const PlantRefusal why = kernel_.start(control.trial(), control.num_steps()); why != PlantRefusal::kNone) {
    if (why == PlantRefusal::kStartDuringTrial)
      spdlog::warn("START of trial {} refused: trial {} is at step {} of {}", control.trial(), at.trial, at.step,
                   kernel_.steps());
    return node_.reject(to_string(why));  // the reset sequence of trial k, as in the in-process run
  }
  command_ready_ = false;
  deadline_misses_ = 0;
  new_trial_ = true;
  node_.counters().trial = control.trial();
  node_.set_state(msg::COMPONENT_RUNNING);
  spdlog::info("trial {}: reset (surface at {:.4f} m)", at.trial, kernel_.surface_height());
  dds::start_chunk(trace_, node_.robot_id(), control.trial(), 0);
  publish(0);
}

void PlantNode::on_command(const msg::ServoCommand& command) {
  std::lock_guard<std::mutex> lock(mutex_);
  node_.counters().received++;
  const Vec3 u = dds::to_vec3(command.command()), m = dds::to_vec3(command.feedforward());
  if (const char* why = checks_.command(u, m)) return node_.reject(why);
  if (command.robot_id() != node_.robot_id())
    return node_.reject(to_string(PlantRefusal::kCommandOutOfOrder));  // not this robot's lockstep
  if (const PlantRefusal why = kernel_.command(command.trial(), command.step(), u, m); why != PlantRefusal::kNone)
    return node_.reject(to_string(why));
  if (latency_us_.size() < latency_us_.capacity())
    latency_us_.push_back(std::chrono::duration<double, std::micro>(Clock::now() - published_at_).count());
  if (realtime_) {
    command_ready_ = true;  // applied at the next tick
    return;
  }
  advance();
}

void PlantNode::advance(bool held) {
  dds::append_command(trace_, kernel_.held_command(), kernel_.held_feedforward(), held);
  const PlantOutput& out = kernel_.advance();
  const std::string fault = kernel_.engine_fault();
  if (const char* why = kernel_.non_finite(); why != nullptr || !fault.empty()) {
    failure_ = "trial " + std::to_string(out.trial) + " step " + std::to_string(out.step - 1) + ": " +
               (why != nullptr ? std::string("the integration of the plant produced ") + why
                               : std::string("the ") + kernel_.engine().name() + " engine: " + fault) +
               "; stopping, nothing of it published";
    node_.fail(failure_);
    return;
  }
  publish(out.step);
  if (realtime_ && out.step == kernel_.steps()) {
    finished_trial_ = out.trial;
    finished_late_ = deadline_misses_;
    report_pending_ = true;
  }
}

void PlantNode::report_trial_deadlines(int trial, std::uint32_t late, std::uint32_t dds_at_start) {
  const std::uint32_t dds_misses = dds_deadline_misses() - dds_at_start;
  dds_deadline_misses_total_ += dds_misses;
  deadline_misses_total_ += late;
  auto level = late > 0 || dds_misses > 0 ? spdlog::level::warn : spdlog::level::info;
  spdlog::log(level, "trial {}: {} commands late (held); DDS deadline QoS: {} requested-deadline misses", trial, late,
              dds_misses);
}

void PlantNode::run_realtime() {
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_Hz_));
  Clock::time_point tick = Clock::now();
  std::uint32_t dds_at_start = 0;
  while (!component::stop_requested()) {
    bool report = false, between_trials = false, starting = false;
    int finished_trial = 0;
    std::uint32_t finished_late = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      std::swap(report, report_pending_);
      finished_trial = finished_trial_;
      finished_late = finished_late_;
      between_trials = kernel_.between_trials();
      if (!between_trials && new_trial_) {  // the first tick is one period after step 0 was published
        tick = published_at_ + period;
        new_trial_ = false;
        starting = true;
      }
    }
    if (report) report_trial_deadlines(finished_trial, finished_late, dds_at_start);
    if (between_trials) {  // wait for START
      component::wait_for_stop(std::chrono::milliseconds(1));
      tick = Clock::now() + period;
      continue;
    }
    if (starting) dds_at_start = dds_deadline_misses();
    std::this_thread::sleep_until(tick);
    const auto due = tick, woke = Clock::now();
    tick += period;
    std::lock_guard<std::mutex> lock(mutex_);
    if (kernel_.between_trials()) continue;
    if (tick - woke < period / 2) {
      // The plant itself woke late: keeping the schedule would give the servo less than half a period
      // for the next command (after a long delay, none: a burst of late commands). Start it afresh.
      tick = woke + period;
      if (component::worth_logging(++overruns_))
        spdlog::warn("trial {} step {}: the plant woke {:.0f} us after its tick; schedule restarted ({} so far)",
                     kernel_.output().trial, kernel_.output().step,
                     std::chrono::duration<double, std::micro>(woke - due).count(), overruns_);
    }
    const bool held = !command_ready_;
    if (held) {
      ++deadline_misses_;
      node_.counters().deadline_misses++;
      if (component::worth_logging(deadline_misses_))
        spdlog::warn(
            "trial {} step {}: command late, holding the last one ({} late this trial; woke {:.0f} us "
            "after the tick, {:.0f} us after x(j) went out)",
            kernel_.output().trial, kernel_.output().step, deadline_misses_,
            std::chrono::duration<double, std::micro>(woke - due).count(),
            std::chrono::duration<double, std::micro>(woke - published_at_).count());
    }
    command_ready_ = false;
    advance(held);
  }
}

void PlantNode::publish(int j) {
  const auto step = static_cast<std::uint32_t>(j);
  const auto trial = static_cast<std::uint32_t>(kernel_.output().trial);
  const auto now = Clock::now();
  if (j > 0 && period_us_.size() < period_us_.capacity())
    period_us_.push_back(std::chrono::duration<double, std::micro>(now - published_at_).count());
  published_at_ = now;
  const PlantOutput& out = kernel_.output();
  dds::stamp(joint_state_, node_.robot_id(), trial, step);
  dds::from_state(out.measured, joint_state_);
  node_.publish_required(joint_state_writer_, joint_state_);  // the servo waits on it
  dds::stamp(plant_state_, node_.robot_id(), trial, step);
  dds::from_state(out.true_state, out.force_true, j * kernel_.dt(), plant_state_);
  plant_state_.deadline_misses(deadline_misses_);
  (void)node_.publish(plant_state_writer_, plant_state_);  // a tap for tools: counted if refused
  node_.counters().published += 2;
  node_.counters().step = step;
  if (j > 0 && j % dds::kTraceChunkSteps == 0) {
    write_trace();
    dds::start_chunk(trace_, node_.robot_id(), trial, step);
  }
  dds::append_state(trace_, out.measured, out.true_state, out.force_true);
  if (j == kernel_.steps()) write_trace();
}

void PlantNode::write_trace() {
  trace_.deadline_misses(deadline_misses_);
  node_.publish_required(trace_writer_, trace_);
  node_.counters().published++;
}

std::string PlantNode::timing_report() {
  std::lock_guard<std::mutex> lock(mutex_);
  YAML::Emitter out;
  out.SetDoublePrecision(6);  // figures of a measurement: six digits, not the double's 17
  out << YAML::Comment(
      "step_*: the step period, from x(j) going out to x(j + 1) going out, the whole cost of a step in\n"
      "lockstep (in realtime mode the tick) [us]; latency_*: the command latency, from x(j) going out to u(j)\n"
      "coming in [us]" +
      std::string(realtime_ ? "\nrealtime: deadline_misses: commands held for being late; dds_deadline_misses: "
                              "Fast DDS's requested-deadline misses;\ntick_overruns: ticks the plant itself woke "
                              "too late for (schedule restarted, not counted as misses);\n"
                              "slow_command_deliveries: commands that took more than half a period from the "
                              "servo's write() to the plant"
                            : ""));
  out << YAML::BeginMap << YAML::Key << "steps" << YAML::Value << period_us_.size();
  auto figures = [&out](std::vector<double> v, const std::string& prefix) {
    if (v.empty()) {
      out << YAML::Key << prefix + "median_us" << YAML::Value << std::numeric_limits<double>::quiet_NaN();
      return;
    }
    std::sort(v.begin(), v.end());
    const auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
    out << YAML::Key << prefix + "median_us" << YAML::Value << at(0.5) << YAML::Key << prefix + "p99_us" << YAML::Value
        << at(0.99) << YAML::Key << prefix + "max_us" << YAML::Value << v.back();
  };
  figures(period_us_, "step_");
  figures(latency_us_, "latency_");
  if (realtime_)
    out << YAML::Key << "deadline_misses" << YAML::Value << deadline_misses_total_ << YAML::Key << "dds_deadline_misses"
        << YAML::Value << dds_deadline_misses_total_ << YAML::Key << "tick_overruns" << YAML::Value << overruns_
        << YAML::Key << "slow_command_deliveries" << YAML::Value << slow_deliveries_.count();
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace mrlc
