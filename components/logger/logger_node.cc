// logger_node.cc -- see logger_node.h.
#include "logger_node.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>

#include "mrlc/dds/convert.h"
#include "mrlc/dds/trace.h"
#include "mrlc/table.h"

namespace mrlc {

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;

namespace {

using Topic = RecordedTopic;

/// The launcher prints stdout lines with this prefix bare, as the run's table.
constexpr std::string_view kTableMarker = "|table| ";
/// After the last trial, how long the logger waits for the learner to confirm it has heard so.
constexpr auto kLearnerConfirm = std::chrono::seconds(5);
/// At a stop, how long a trial with its summary may still take to complete (the launcher's stop timeout
/// before SIGKILL is 2 s by default).
constexpr auto kDrainAtStop = std::chrono::milliseconds(800);
/// The roles whose heartbeats the logger reads (and records): the role table's, in its order, which is the
/// order of McapChannel's status channels.
const std::vector<std::string_view>& status_roles() {
  static const std::vector<std::string_view> roles = [] {
    std::vector<std::string_view> read = dds::status_roles_read_by(dds::roles::kLogger);
    if (read.size() != kMcapChannels - static_cast<std::size_t>(McapChannel::kStatusPlant))
      throw std::logic_error("the logger reads " + std::to_string(read.size()) +
                             " heartbeats in the role table, but run.mcap has a channel for 4");
    return read;
  }();
  return roles;
}

/// UTC now, to the millisecond: 2026-12-15T15:02:03.123Z.
std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", utc.tm_year + 1900, utc.tm_mon + 1, utc.tm_mday,
                     utc.tm_hour, utc.tm_min, utc.tm_sec, ms);
}

void print_table_line(const std::string& line) {
  std::printf("%.*s%s\n", static_cast<int>(kTableMarker.size()), kTableMarker.data(), line.c_str());
}

}  // namespace

std::string executable_path(const char* argv0) {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (!error) return self.string();
  const fs::path absolute = fs::absolute(argv0, error);
  return error ? std::string(argv0) : absolute.lexically_normal().string();
}

LoggerMetadata::LoggerMetadata(fs::path path, const component::Options& options, const LoadedConfig& loaded,
                               std::string executable)
    : path_(std::move(path)),
      options_(options),
      sources_(loaded.sources),
      seed_(loaded.config.experiment.seed),
      trials_(loaded.config.experiment.trials),
      steps_(loaded.config.task.steps),
      executable_(std::move(executable)),
      start_(utc_now()) {}

void LoggerMetadata::write_start() const {
  YAML::Emitter out;
  out << YAML::BeginMap;
  common(out);
  out << YAML::EndMap;
  write(out);
}

void LoggerMetadata::write_end(const LoggerReport& report) const {
  YAML::Emitter out;
  out << YAML::BeginMap;
  common(out);
  out << YAML::Key << "end_time_utc" << YAML::Value << YAML::DoubleQuoted << utc_now();
  out << YAML::Key << "status" << YAML::Value << YAML::DoubleQuoted << to_string(report.status);
  out << YAML::Key << "trials_written" << YAML::Value << report.recorded.trials_written;
  out << YAML::Key << "samples" << YAML::Value << YAML::BeginMap;
  for (std::size_t t = 0; t < kRecordedTopics; ++t)
    out << YAML::Key << topic_name(static_cast<Topic>(t)) << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
        << "received" << YAML::Value << report.recorded.counts[t].received << YAML::Key << "rejected" << YAML::Value
        << report.recorded.counts[t].rejected << YAML::EndMap;
  out << YAML::EndMap;
  out << YAML::Key << "feedforward_mismatches" << YAML::Value << report.recorded.feedforward_mismatches;
  out << YAML::Key << "intruder_samples" << YAML::Value << report.intruder_samples
      << YAML::Comment("samples of writers that are not this run's own, rejected by the logger");
  out << YAML::Key << "rejected_by_role"
      << YAML::Comment("every sample a role rejected (intruders' included), as of its last heartbeat") << YAML::Value
      << YAML::BeginMap;
  for (const auto& [role, count] : report.rejected_by_role) out << YAML::Key << role << YAML::Value << count;
  out << YAML::EndMap;
  out << YAML::Key << "incomplete_trials" << YAML::Value;
  if (report.recorded.incomplete.empty()) out << YAML::Flow;
  out << YAML::BeginSeq;
  for (const auto& trial : report.recorded.incomplete)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "trial" << YAML::Value << trial.trial << YAML::Key << "reason"
        << YAML::Value << YAML::DoubleQuoted << trial.reason << YAML::EndMap;
  out << YAML::EndSeq;
  if (report.mcap) {
    const McapReport& m = *report.mcap;
    out << YAML::Key << "mcap" << YAML::Comment("run.mcap: the messages written per topic, one per sample received")
        << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "file" << YAML::Value << YAML::DoubleQuoted << m.file;
    out << YAML::Key << "status" << YAML::Value << YAML::DoubleQuoted << m.status;
    out << YAML::Key << "compression" << YAML::Value << m.compression;
    out << YAML::Key << "bytes" << YAML::Value << m.bytes;
    out << YAML::Key << "chunks" << YAML::Value << m.chunks;
    out << YAML::Key << "messages" << YAML::Value << YAML::BeginMap;
    for (const auto& topic : m.topics) out << YAML::Key << topic.leaf << YAML::Value << topic.messages;
    out << YAML::EndMap;
    out << YAML::Key << "lost" << YAML::Comment("samples missing from a writer's sequence numbers") << YAML::Value
        << YAML::BeginMap;
    for (const auto& topic : m.topics) out << YAML::Key << topic.leaf << YAML::Value << topic.lost;
    out << YAML::EndMap;
    if (!m.carried_over.from.empty()) {
      out << YAML::Key << "carried_over" << YAML::Comment("a resumed run: the earlier trials' messages, copied")
          << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "from" << YAML::Value << YAML::DoubleQuoted << m.carried_over.from;
      out << YAML::Key << "before_trial" << YAML::Value << m.carried_over.before_trial;
      out << YAML::Key << "messages" << YAML::Value << m.carried_over.messages;
      if (!m.carried_over.note.empty())
        out << YAML::Key << "note" << YAML::Value << YAML::DoubleQuoted << m.carried_over.note;
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  write(out);
}

void LoggerMetadata::common(YAML::Emitter& out) const {
  out << YAML::Key << "version" << YAML::Value << YAML::DoubleQuoted << MRLC_VERSION;
  out << YAML::Key << "role" << YAML::Value << YAML::DoubleQuoted << options_.role;
  out << YAML::Key << "seed" << YAML::Value << seed_;
  out << YAML::Key << "robot_id" << YAML::Value << options_.robot_id;
  out << YAML::Key << "domain" << YAML::Value << options_.domain;
  out << YAML::Key << "trials" << YAML::Value << trials_;
  out << YAML::Key << "steps_per_trial" << YAML::Value << steps_;
  out << YAML::Key << "config_sources" << YAML::Value << YAML::BeginSeq;
  for (const auto& source : sources_) out << YAML::DoubleQuoted << source;
  out << YAML::EndSeq;
  out << YAML::Key << "start_time_utc" << YAML::Value << YAML::DoubleQuoted << start_;
  out << YAML::Key << "executable" << YAML::Value << YAML::DoubleQuoted << executable_;
}

void LoggerMetadata::write(const YAML::Emitter& out) const {
  if (!out.good()) throw std::runtime_error("metadata.yaml: " + out.GetLastError());
  write_text_file(path_, std::string("# mrlc_logger: how this run was recorded\n") + out.c_str() + "\n");
}

LoggerFiles::LoggerFiles(const fs::path& dir, bool append) : files_(dir, {"deadline_misses"}, /*steps=*/true, append) {}

void LoggerFiles::write(const LoggerKernel::Written& trial) {
  try {
    files_.write(*trial.record, trial.summary, {static_cast<double>(trial.deadline_misses)});
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(e.what()) +
                             ": remove the cause, then resume the run (deploy/launch --resume --out DIR)");
  }
  if (!header_printed_) {
    const std::string header = format_table_header();
    const auto newline = header.find('\n');
    print_table_line(header.substr(0, newline));
    if (newline != std::string::npos) print_table_line(header.substr(newline + 1));
    header_printed_ = true;
  }
  print_table_line(format_table_row(trial.summary));
  std::fflush(stdout);
}

LoggerStart prepare_logger_directory(const fs::path& dir, const LoadedConfig& loaded) {
  LoggerStart start;
  for (const char* file : {"summary.csv", "steps.csv", "learner_state.csv", "learner_state.next.csv"})
    start.resuming = start.resuming || fs::exists(dir / file);
  if (!start.resuming) {
    create_run_directory(dir);
    return start;
  }
  start.first_trial = prepare_resume(dir, loaded.config.task.steps, /*with_steps=*/true, /*repair=*/false).next_trial;
  std::ifstream previous(dir / "config.yaml");
  const std::string before((std::istreambuf_iterator<char>(previous)), std::istreambuf_iterator<char>());
  if (before != loaded.effective_yaml)
    throw std::runtime_error("cannot resume " + dir.string() + " with another configuration than its config.yaml");
  if (fs::exists(dir / "metadata.yaml")) keep_until_trial(dir, "metadata.yaml", start.first_trial);
  if (fs::exists(dir / RunRecording::kFileName)) keep_until_trial(dir, RunRecording::kFileName, start.first_trial);
  // The first file kept at this trial holds every trial before it: an attempt that failed again before a
  // new trial was written holds no more than that.
  const fs::path earlier = dir / ("run.until-trial-" + std::to_string(start.first_trial) + ".mcap");
  if (fs::exists(earlier)) start.earlier_recording = earlier;
  spdlog::info("resuming the run in {} at trial {}", dir.string(), start.first_trial);
  return start;
}

std::vector<RunRecording::ChannelSpec> recording_channels(dds::Node& node) {
  const auto seconds = [](const eprosima::fastrtps::Duration_t& d) -> std::string {
    if (d == eprosima::fastrtps::c_TimeInfinite) return "infinite";
    return fmt::format("{}", d.to_ns() * 1e-9);
  };
  std::vector<RunRecording::ChannelSpec> specs;
  const auto add = [&](std::string leaf, std::string topic, std::string type_name, std::string_view profile) {
    mcap::StringMap m;
    m["dds.type_name"] = type_name;
    m["dds.writers"] = "1";
    m["dds.qos_profile"] = std::string(profile);
    fdds::DataWriterQos qos;
    if (node.participant().publisher()->get_datawriter_qos_from_profile(std::string(profile), qos) ==
        ReturnCode_t::RETCODE_OK) {
      const bool reliable = qos.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS;
      m["dds.reliability"] = reliable ? "RELIABLE" : "BEST_EFFORT";
      if (reliable) m["dds.max_blocking_time_s"] = seconds(qos.reliability().max_blocking_time);
      m["dds.durability"] =
          qos.durability().kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS ? "TRANSIENT_LOCAL" : "VOLATILE";
      m["dds.history"] = qos.history().kind == fdds::KEEP_ALL_HISTORY_QOS
                             ? std::string("KEEP_ALL")
                             : "KEEP_LAST " + std::to_string(qos.history().depth);
      m["dds.deadline_s"] = seconds(qos.deadline().period);
      m["dds.ownership"] = "SHARED";
      m["dds.keyed"] = "false";
    }
    specs.push_back({std::move(leaf), std::move(topic), std::move(type_name), std::move(m)});
  };
  const auto robot_topic = [&](const dds::TopicSpec& spec, std::string type_name) {
    add(std::string(spec.leaf), dds::topic_name(node.robot_id(), spec), std::move(type_name), spec.writer_profile);
  };
  robot_topic(dds::topics::kPlantTrace, msg::PlantTracePubSubType().getName());
  robot_topic(dds::topics::kForceTrace, msg::ForceTracePubSubType().getName());
  robot_topic(dds::topics::kFeedforward, msg::FeedforwardProfilePubSubType().getName());
  robot_topic(dds::topics::kTrialSummary, msg::TrialSummaryPubSubType().getName());
  robot_topic(dds::topics::kTrialControl, msg::TrialControlPubSubType().getName());
  for (std::string_view role : status_roles())
    add("status/" + std::string(role), dds::status_topic_name(node.robot_id(), std::string(role)),
        msg::ComponentStatusPubSubType().getName(), dds::topics::kStatus.writer_profile);
  return specs;
}

template <class PubSubT>
void LoggerNode::record(McapChannel channel, const typename PubSubT::type& sample, const fdds::SampleInfo& info) {
  if (recording_ != nullptr) recording_->add<PubSubT>(channel, sample, info);
}

template <class Chunk, class Add>
void LoggerNode::on_chunk(Topic topic, const Chunk& chunk, Add&& add) {
  std::lock_guard<std::mutex> lock(mutex_);
  node_.counters().received++;
  const int k = static_cast<int>(chunk.trial());
  if (const char* why = dds::chunk_error(chunk, node_.robot_id(), steps_, checks_))
    return rejected(topic, chunk, kernel_.refused(topic, why));
  if (const char* why = kernel_.chunk(topic, k, chunk.step(), Clock::now(), add)) return rejected(topic, chunk, why);
  node_.counters().step = chunk.step();
  if (kernel_.complete(k) || !kernel_.integrity_error().empty()) wake_.notify_one();
}

template <class Sample>
void LoggerNode::rejected(Topic topic, const Sample& sample, const char* why) {
  if (const std::uint64_t n = node_.count_rejected(why); component::worth_logging(n))
    spdlog::warn("{} sample rejected (robot {}, trial {}, step {}): {} [{} so far for this reason]", topic_name(topic),
                 sample.robot_id(), sample.trial(), sample.step(), why, n);
}

LoggerNode::LoggerNode(const Config& config, dds::Node& node, LoggerFiles& files, LoggerReport& report, int first_trial,
                       RunRecording* recording)
    : steps_(config.task.steps),
      trials_(config.experiment.trials),
      checks_(config.plant),
      node_(node),
      files_(files),
      report_(report),
      recording_(recording),
      kernel_(config, first_trial, component::silence_limit(node.options()), Clock::now()),
      plant_trace_reader_(node.reader<msg::PlantTracePubSubType>(
          dds::topics::kPlantTrace,
          [this](const msg::PlantTrace& chunk, const auto& info) {
            record<msg::PlantTracePubSubType>(McapChannel::kPlantTrace, chunk, info);
            on_chunk(Topic::kPlantTrace, chunk, [&](TrialAssembler& assembler, std::vector<char>& held) {
              const auto verdict = dds::add_chunk(chunk, assembler, /*with_commands=*/true);
              if (verdict == TrialAssembler::Verdict::kAccepted)
                std::copy(chunk.held().begin(), chunk.held().end(), held.begin() + chunk.step());
              return verdict;
            });
          })),
      force_trace_reader_(node.reader<msg::ForceTracePubSubType>(
          dds::topics::kForceTrace,
          [this](const msg::ForceTrace& chunk, const auto& info) {
            record<msg::ForceTracePubSubType>(McapChannel::kForceTrace, chunk, info);
            on_chunk(Topic::kForceTrace, chunk,
                     [&](TrialAssembler& assembler, std::vector<char>&) { return dds::add_chunk(chunk, assembler); });
          })),
      feedforward_reader_(node.reader<msg::FeedforwardProfilePubSubType>(
          dds::topics::kFeedforward,
          [this](const msg::FeedforwardProfile& p, const auto& info) {
            record<msg::FeedforwardProfilePubSubType>(McapChannel::kFeedforward, p, info);
            on_profile(p);
          })),
      summary_reader_(node.reader<msg::TrialSummaryPubSubType>(dds::topics::kTrialSummary,
                                                               [this](const msg::TrialSummary& s, const auto& info) {
                                                                 record<msg::TrialSummaryPubSubType>(
                                                                     McapChannel::kSummary, s, info);
                                                                 on_summary(s);
                                                               })),
      control_reader_(node.reader<msg::TrialControlPubSubType>(
          dds::topics::kTrialControl, [this](const msg::TrialControl& c, const auto& info) {
            record<msg::TrialControlPubSubType>(McapChannel::kControl, c, info);
            on_control(c);
          })) {
  for (std::size_t r = 0; r < status_roles().size(); ++r) {
    const std::string role(status_roles()[r]);
    const auto channel = static_cast<McapChannel>(static_cast<std::size_t>(McapChannel::kStatusPlant) + r);
    status_readers_.push_back(
        node.status_reader(role, [this, role, channel](const msg::ComponentStatus& st, const auto& info) {
          record<msg::ComponentStatusPubSubType>(channel, st, info);
          std::lock_guard<std::mutex> lock(mutex_);
          report_.rejected_by_role[role] = st.samples_rejected();
          if (role == dds::roles::kLearner && st.state() == msg::COMPONENT_STOPPING &&
              static_cast<int>(st.trial()) >= trials_) {
            learner_done_ = true;
            wake_.notify_all();
          }
        }));
  }
  profile_.resize(static_cast<std::size_t>(steps_));
}

int LoggerNode::run() {
  node_.counters().trial = static_cast<std::uint32_t>(kernel_.next_trial());  // READY says where it resumes
  // Each topic has exactly one writer.
  if (!node_.wait_for_peers(
          {&plant_trace_reader_, &force_trace_reader_, &feedforward_reader_, &summary_reader_, &control_reader_})) {
    spdlog::info("stopped before every peer matched; nothing recorded");
    report_.status = {RunStatus::Kind::kStoppedBeforePeers, 0, ""};
    return 0;
  }
  const auto start = Clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  kernel_.restart_silence(start);  // the silence before trial 0 (discovery) does not count
  component::PauseDetector pause;
  while (!component::stop_requested()) {
    // Before any write: the trial of the conflict may be complete, and which of its two writers is the
    // real one is unknown, so nothing is written once the conflict is seen.
    if (!kernel_.integrity_error().empty())
      throw std::runtime_error("integrity error: " + kernel_.integrity_error() +
                               " (two writers of one topic): stopping; the trials recorded before are whole");
    if (kernel_.can_write()) {
      write(lock);
      pause.reset();  // writing is not a pause
      continue;
    }
    if (const auto gap = pause.poll(); gap > Clock::duration::zero()) kernel_.leave_out(gap);
    const LoggerKernel::Action action = kernel_.poll(Clock::now());
    if (action.kind == LoggerKernel::Action::kDone) break;
    if (action.kind == LoggerKernel::Action::kGaveUp)
      gave_up(action);
    else if (action.kind == LoggerKernel::Action::kWait)
      wake_.wait_for(lock, std::chrono::milliseconds(100));
  }
  if (kernel_.next_trial() < trials_) {
    spdlog::info("stopping at trial {} of {}: writing the complete trials still pending", kernel_.next_trial(),
                 trials_);
    write_pending_at_stop(lock);
  } else {
    // The learner commits its last state once it hears that the last trial is recorded (heartbeats are
    // best effort, repeated every 250 ms): stay until it says so, or a few seconds.
    const auto until = Clock::now() + kLearnerConfirm;
    while (!learner_done_ && !component::stop_requested() && Clock::now() < until)
      wake_.wait_for(lock, std::chrono::milliseconds(50));
    if (!learner_done_ && !component::stop_requested())
      spdlog::warn("the learner did not confirm the end of the run within {} s",
                   std::chrono::duration_cast<std::chrono::seconds>(kLearnerConfirm).count());
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  report_.recorded = kernel_.report();
  report_.intruder_samples = node_.intruder_samples();
  log_summary(wall);
  const std::size_t incomplete = report_.recorded.incomplete.size();
  if (kernel_.next_trial() < trials_) {  // interrupted: whatever was complete is written
    report_.status = {RunStatus::Kind::kStoppedAtTrial, kernel_.next_trial(), ""};
    return 0;
  }
  if (incomplete > 0) {
    report_.status = {RunStatus::Kind::kCompletedWithGaps, static_cast<long long>(incomplete), ""};
    return 1;
  }
  report_.status = {RunStatus::Kind::kCompleted, 0, ""};
  return 0;
}

void LoggerNode::on_profile(const msg::FeedforwardProfile& profile) {
  std::lock_guard<std::mutex> lock(mutex_);
  node_.counters().received++;
  if (profile.robot_id() != node_.robot_id())
    return rejected(Topic::kFeedforward, profile, kernel_.refused(Topic::kFeedforward, "profile of another robot"));
  if (dds::profile_steps(profile) != steps_)
    return rejected(Topic::kFeedforward, profile, kernel_.refused(Topic::kFeedforward, "profile of the wrong length"));
  dds::to_profile(profile, profile_);
  if (const char* why = kernel_.profile(static_cast<int>(profile.trial()), profile_, Clock::now()))
    rejected(Topic::kFeedforward, profile, why);
}

void LoggerNode::on_summary(const msg::TrialSummary& summary) {
  std::lock_guard<std::mutex> lock(mutex_);
  node_.counters().received++;
  if (summary.robot_id() != node_.robot_id())
    return rejected(Topic::kSummary, summary, kernel_.refused(Topic::kSummary, "summary of another robot"));
  if (const char* why = kernel_.summary(dds::to_summary(summary), summary.deadline_misses(), Clock::now()))
    return rejected(Topic::kSummary, summary, why);
  wake_.notify_one();
}

void LoggerNode::on_control(const msg::TrialControl& control) {
  std::lock_guard<std::mutex> lock(mutex_);
  node_.counters().received++;
  if (control.robot_id() != node_.robot_id())
    return rejected(Topic::kControl, control, kernel_.refused(Topic::kControl, "control of another robot"));
  const int k = static_cast<int>(control.trial());
  const char* why = nullptr;
  switch (control.command()) {
    case msg::TRIAL_START: {
      if (static_cast<int>(control.num_steps()) != steps_)
        spdlog::error(
            "START({}) announces {} steps, the configuration has {}: is every role on the same "
            "configuration?",
            k, control.num_steps(), steps_);
      bool restarted = false;
      why = kernel_.start(k, static_cast<int>(control.num_steps()), Clock::now(), &restarted);
      if (restarted) spdlog::warn("trial {} started again: its record starts over", k);
      if (why == nullptr) spdlog::debug("trial {} started", k);
      break;
    }
    case msg::TRIAL_END:
      spdlog::debug("trial {} ended", k);
      why = kernel_.end(k);
      break;
    case msg::TRIAL_ABORT:
      spdlog::error("trial {} aborted by the learner at step {}: {}", k, control.step(), control.reason().c_str());
      why = kernel_.abort(k, control.reason().c_str(), Clock::now());
      wake_.notify_one();
      break;
    default:
      why = kernel_.refused(Topic::kControl, "unknown trial command");
  }
  if (why != nullptr) rejected(Topic::kControl, control, why);
}

void LoggerNode::report_progress() {
  node_.set_state(msg::COMPONENT_RUNNING);
  node_.counters().trial = static_cast<std::uint32_t>(kernel_.next_trial());
  node_.beat();
}

void LoggerNode::gave_up(const LoggerKernel::Action& action) {
  spdlog::error("trial {} not recorded: {}", action.trial, action.reason);
  report_progress();
}

void LoggerNode::write(std::unique_lock<std::mutex>& lock) {
  LoggerKernel::Slot& slot = kernel_.begin_write();
  lock.unlock();
  const LoggerKernel::Written written = kernel_.prepare(slot);
  const int k = written.record->trial;
  if (written.mismatches > 0)
    spdlog::error("trial {}: the servo's feedforward differs from the learner's m_{} at {} of {} steps", k, k,
                  written.mismatches, steps_);
  // Every sample of the trial is in run.mcap already (recorded before the kernel saw it): on disk before
  // the trial is in steps.csv, so that a kill leaves run.mcap with every trial of steps.csv.
  if (recording_ != nullptr) recording_->flush();
  files_.write(written);
  lock.lock();
  kernel_.end_write(slot, written);
  report_progress();
  spdlog::debug("trial {} written", k);
}

void LoggerNode::write_pending_at_stop(std::unique_lock<std::mutex>& lock) {
  const auto drain_until = Clock::now() + kDrainAtStop;
  for (;;) {
    const LoggerKernel::Action action = kernel_.poll_at_stop(Clock::now(), drain_until);
    if (action.kind == LoggerKernel::Action::kDone) break;
    if (action.kind == LoggerKernel::Action::kWrite)
      write(lock);
    else if (action.kind == LoggerKernel::Action::kGaveUp)
      gave_up(action);
    else
      wake_.wait_until(lock, drain_until);
  }
  for (const auto& trial : kernel_.close_in_flight())
    spdlog::warn("trial {} not recorded: {}", trial.trial, trial.reason);
}

void LoggerNode::log_summary(double wall_s) {
  std::vector<std::string> counts;
  for (std::size_t t = 0; t < kRecordedTopics; ++t)
    counts.push_back(fmt::format("{} {}/{}", topic_name(static_cast<Topic>(t)), report_.recorded.counts[t].received,
                                 report_.recorded.counts[t].rejected));
  spdlog::info("{} of {} trials written in {:.2f} s, {} not recorded; samples received/rejected: {}",
               report_.recorded.trials_written, trials_, wall_s, report_.recorded.incomplete.size(),
               fmt::join(counts, ", "));
}

}  // namespace mrlc
