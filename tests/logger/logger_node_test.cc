// The logger's DDS adapter (components/logger/logger_node.h) driven in one process over a private domain:
// test participants stand in for the plant (plant_trace), the force sensor (force_trace) and the learner
// (feedforward, trial_summary, trial_control, its heartbeat), another for a stranger. What the adapter adds to
// its kernel is checked at its ports and in the run directory: the trials it receives are written byte for
// byte as the logger kernel and TrialFiles write the same samples (what mrlc_inprocess does); a stranger's,
// a non-finite, a malformed, another robot's and a late sample are rejected, counted and never written; the
// servo's feedforward is checked against the learner's profile; two different chunks for the same steps stop
// the run; metadata.yaml says how the run ended.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "logger_node.h"
#include "mrlc/config_loader.h"
#include "mrlc/dds/convert.h"
#include "mrlc/dds/node.h"
#include "mrlc/dds/participant.h"
#include "mrlc/dds/peers.h"
#include "mrlc/dds/topics.h"
#include "mrlc/dds/trace.h"
#include "mrlc/experiment.h"
#include "mrlc/kernels/logger_kernel.h"
#include "mrlc/run_files.h"

// After Eigen (through the headers above): the generated TypeObject code makes Eigen's enum compares ambiguous.
#include <mrlc_idl/mrlcPubSubTypes.h>
#include <mrlc_idl/mrlcTypeObject.h>

namespace mrlc {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
constexpr const char* kToken = "logger-node-test-token";
constexpr int kSteps = 150;  // two trace chunks a trial (128 steps each)
constexpr int kTrials = 2;
constexpr std::uint32_t kDeadlineMisses = 3;  // in each summary: summary.csv's extra column

int domain() {
  const char* text = std::getenv("MRLC_TEST_DOMAIN");
  return text != nullptr ? std::atoi(text) : 208;
}

LoadedConfig loaded_config() {
  return load_config({std::string(MRLC_SOURCE_DIR) + "/config/seiko_tt3000.yaml"},
                     {"task.steps=" + std::to_string(kSteps), "experiment.trials=" + std::to_string(kTrials)});
}

/// What the plant, the force sensor and the learner send of one trial (run in process).
struct Trial {
  TrialRecord record;
  TrialSummary summary;
  FeedforwardProfile m;
};

std::vector<Trial> run_trials(const Config& config) {
  Experiment experiment(config);
  std::vector<Trial> trials(kTrials);
  for (int k = 0; k < kTrials; ++k) {
    Trial& t = trials[static_cast<std::size_t>(k)];
    for (int j = 0; j < kSteps; ++j) t.m.emplace_back(0.002 * (k + 1) * j, -0.001 * j, 0.0005 * j);
    experiment.run_trial(k, t.m, t.record);
    t.summary = experiment.summarise(t.record);
  }
  return trials;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// summary.csv and steps.csv as the logger kernel hands the trials out and TrialFiles writes them, the
/// summaries with kDeadlineMisses: the bytes the adapter must write for the same samples. `profiles`: the
/// learner's m_k per trial (the trial's own m if empty).
void write_reference(const Config& config, const std::vector<Trial>& trials, const fs::path& dir,
                     const std::vector<FeedforwardProfile>& profiles = {}) {
  fs::create_directories(dir);
  const auto now = LoggerKernel::Clock::now();
  LoggerKernel kernel(config, 0, std::chrono::hours(1), now);
  TrialFiles files(dir, {"deadline_misses"}, /*steps=*/true, /*append=*/false);
  for (const Trial& t : trials) {
    const int k = t.record.trial;
    ASSERT_EQ(kernel.start(k, kSteps, now), nullptr);
    ASSERT_EQ(kernel.profile(k, profiles.empty() ? t.m : profiles[static_cast<std::size_t>(k)], now), nullptr);
    ASSERT_EQ(kernel.take_traces(t.record, now), nullptr);
    ASSERT_EQ(kernel.summary(t.summary, kDeadlineMisses, now), nullptr);
    ASSERT_EQ(kernel.poll(now).kind, LoggerKernel::Action::kWrite);
    LoggerKernel::Slot& slot = kernel.begin_write();
    const LoggerKernel::Written written = kernel.prepare(slot);
    files.write(*written.record, written.summary, {static_cast<double>(written.deadline_misses)});
    kernel.end_write(slot, written);
  }
}

/// The plant_trace chunk of trial r.trial that starts at step `first`, as the plant publishes it.
msg::PlantTrace plant_chunk(const TrialRecord& r, int first, std::uint32_t robot = 0) {
  msg::PlantTrace c;
  dds::start_chunk(c, robot, static_cast<std::uint32_t>(r.trial), static_cast<std::uint32_t>(first));
  for (int j = first; j < first + dds::chunk_states(first, kSteps); ++j) {
    const auto s = static_cast<std::size_t>(j);
    dds::append_state(c, r.measured[s], r.true_state[s], r.force_true[s]);
  }
  for (int j = first; j < first + dds::chunk_commands(first, kSteps); ++j) {
    const auto s = static_cast<std::size_t>(j);
    dds::append_command(c, r.command[s], r.feedforward[s], /*held=*/false);
  }
  return c;
}

msg::ForceTrace force_chunk(const TrialRecord& r, int first) {
  msg::ForceTrace c;
  dds::start_chunk(c, 0, static_cast<std::uint32_t>(r.trial), static_cast<std::uint32_t>(first));
  for (int j = first; j < first + dds::chunk_states(first, kSteps); ++j)
    dds::append_force(c, r.force_measured[static_cast<std::size_t>(j)]);
  return c;
}

msg::TrialControl control(std::uint32_t trial, msg::TrialCommand command, const std::string& reason = "") {
  msg::TrialControl c;
  c.robot_id(0), c.trial(trial), c.step(0), c.num_steps(kSteps);
  c.command(command);
  c.reason(reason);
  return c;
}

msg::TrialSummary summary_sample(const TrialSummary& s, std::uint32_t robot = 0) {
  msg::TrialSummary out;
  out.robot_id(robot), out.trial(static_cast<std::uint32_t>(s.trial)), out.step(kSteps);
  dds::from_summary(s, out);
  out.deadline_misses(kDeadlineMisses);
  return out;
}

msg::FeedforwardProfile profile_sample(int trial, const FeedforwardProfile& m) {
  msg::FeedforwardProfile p;
  p.robot_id(0), p.trial(static_cast<std::uint32_t>(trial)), p.step(0);
  dds::from_profile(m, p);
  return p;
}

/// A participant of the test, announcing `role` with the run's token (or nothing: a stranger).
std::unique_ptr<dds::Participant> participant(const std::string& name, const std::string& role) {
  dds::ParticipantOptions options;
  options.domain_id = static_cast<std::uint32_t>(domain());
  options.profiles_file = dds::default_profiles_file();
  options.name = name;
  options.type_object_registrars = {&registermrlcTypes};
  if (!role.empty()) options.user_data = dds::peer_user_data({kToken, role, 0});
  return std::make_unique<dds::Participant>(options);
}

template <class PubSubT>
dds::Writer<PubSubT> writer(dds::Participant& p, const dds::TopicSpec& spec) {
  return p.create_writer<PubSubT>(dds::topic_name(0, spec), std::string(spec.writer_profile));
}

constexpr auto kPlantTrace = static_cast<std::size_t>(RecordedTopic::kPlantTrace);
constexpr auto kForceTrace = static_cast<std::size_t>(RecordedTopic::kForceTrace);
constexpr auto kFeedforward = static_cast<std::size_t>(RecordedTopic::kFeedforward);
constexpr auto kSummary = static_cast<std::size_t>(RecordedTopic::kSummary);
constexpr auto kControl = static_cast<std::size_t>(RecordedTopic::kControl);

class LoggerNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("MRLC_RUN_TOKEN", kToken, 1);  // the logger's run: the test's peers announce the same
    run_dir_ = fs::temp_directory_path() / ("mrlc_logger_node_test." + std::to_string(::getpid()));
    fs::remove_all(run_dir_);
    fs::create_directories(run_dir_ / "run");
    options_.role = "logger";
    options_.domain = domain();
    options_.run_dir = (run_dir_ / "run").string();
    node_ = std::make_unique<dds::Node>(options_);
    files_.emplace(run_dir_ / "run", /*append=*/false);
    logger_ = std::make_unique<LoggerNode>(loaded_.config, *node_, *files_, report_, 0);
    plant_ = participant("test_plant", "plant");
    force_sensor_ = participant("test_force_sensor", "force_sensor");
    learner_ = participant("test_learner", "learner");
    stranger_ = participant("test_stranger", "");
    plant_trace_.emplace(writer<msg::PlantTracePubSubType>(*plant_, dds::topics::kPlantTrace));
    force_trace_.emplace(writer<msg::ForceTracePubSubType>(*force_sensor_, dds::topics::kForceTrace));
    feedforward_.emplace(writer<msg::FeedforwardProfilePubSubType>(*learner_, dds::topics::kFeedforward));
    summary_.emplace(writer<msg::TrialSummaryPubSubType>(*learner_, dds::topics::kTrialSummary));
    control_.emplace(writer<msg::TrialControlPubSubType>(*learner_, dds::topics::kTrialControl));
    heartbeat_.emplace(learner_->create_writer<msg::ComponentStatusPubSubType>(
        dds::status_topic_name(0, "learner"), std::string(dds::topics::kStatus.writer_profile)));
    forged_.emplace(writer<msg::PlantTracePubSubType>(*stranger_, dds::topics::kPlantTrace));
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    while (plant_trace_->matched_count() < 1 || force_trace_->matched_count() < 1 ||
           feedforward_->matched_count() < 1 || summary_->matched_count() < 1 || control_->matched_count() < 1 ||
           heartbeat_->matched_count() < 1 || forged_->matched_count() < 1) {
      ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the test's endpoints did not match the logger's";
      std::this_thread::sleep_for(10ms);
    }
    result_ = std::async(std::launch::async, [this] { return logger_->run(); });
  }
  void TearDown() override {
    if (result_.valid() && result_.wait_for(0s) != std::future_status::ready) {
      component::request_stop();  // a failed test: end the run (each test is a process of its own)
      result_.wait();
    }
    forged_.reset();
    heartbeat_.reset();
    control_.reset();
    summary_.reset();
    feedforward_.reset();
    force_trace_.reset();
    plant_trace_.reset();
    logger_.reset();
    node_.reset();
    fs::remove_all(run_dir_);
  }

  /// One sample from a writer of the run's peers (counted: received() waits for them).
  template <class Writer, class Sample>
  void put(Writer& writer, const Sample& sample) {
    ASSERT_TRUE(writer->write(sample));
    ++sent_;
  }
  /// Waits until the logger's callbacks have had every sample the peers sent, at most 5 s.
  bool received() {
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (node_->counters().received.load() < sent_)
      if (std::chrono::steady_clock::now() > deadline)
        return false;
      else
        std::this_thread::sleep_for(2ms);
    return true;
  }

  /// Every sample of trial t from the roles that own them: START, m_k (or `m`), the chunks last first, the
  /// summary, END.
  void send(const Trial& t, const FeedforwardProfile* m = nullptr) {
    const auto k = static_cast<std::uint32_t>(t.record.trial);
    put(control_, control(k, msg::TRIAL_START));
    put(feedforward_, profile_sample(t.record.trial, m != nullptr ? *m : t.m));
    // The feedforward topic keeps 1 profile (as the learner paces it, one a trial): the next one must not
    // replace this one before the logger has it.
    ASSERT_TRUE(received()) << "the logger did not receive trial " << k << "'s START and profile";
    for (int first = (kSteps / dds::kTraceChunkSteps) * dds::kTraceChunkSteps; first >= 0;
         first -= dds::kTraceChunkSteps) {
      put(force_trace_, force_chunk(t.record, first));
      put(plant_trace_, plant_chunk(t.record, first));
    }
    put(summary_, summary_sample(t.summary));
    put(control_, control(k, msg::TRIAL_END));
  }

  /// Waits for run() to return, sending the learner's STOPPING heartbeat of the run's end meanwhile (what
  /// the logger waits for after the last trial), at most `timeout`.
  std::optional<int> finish(std::chrono::seconds timeout = 20s) {
    msg::ComponentStatus beat;
    beat.robot_id(0), beat.trial(kTrials), beat.role("learner");
    beat.state(msg::COMPONENT_STOPPING);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (result_.wait_for(50ms) != std::future_status::ready) {
      if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
      (void)heartbeat_->write(beat);  // best effort, as the real heartbeat
    }
    return result_.get();
  }

  /// Waits until the logger has written or given up `trials` trials (its heartbeat's trial), at most 10 s.
  bool trials_done(std::uint32_t trials) {
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (node_->counters().trial.load() < trials)
      if (std::chrono::steady_clock::now() > deadline)
        return false;
      else
        std::this_thread::sleep_for(5ms);
    return true;
  }

  /// metadata.yaml as the logger writes it at the end of this run, read back.
  YAML::Node metadata() {
    LoggerMetadata metadata(run_dir_ / "run" / "metadata.yaml", options_, loaded_, "logger_node_tests");
    metadata.write_end(report_);
    return YAML::LoadFile((run_dir_ / "run" / "metadata.yaml").string());
  }

  void expect_files_equal_reference(const fs::path& reference) {
    for (const char* file : {"summary.csv", "steps.csv"}) {
      const std::string written = read_file(run_dir_ / "run" / file), expected = read_file(reference / file);
      EXPECT_FALSE(expected.empty()) << file;
      EXPECT_TRUE(written == expected) << file << " differs from the logger kernel's for the same samples ("
                                       << written.size() << " bytes, expected " << expected.size() << ")";
    }
  }

  const LoadedConfig loaded_ = loaded_config();
  const std::vector<Trial> trials_ = run_trials(loaded_.config);
  fs::path run_dir_;
  component::Options options_;
  std::unique_ptr<dds::Node> node_;
  std::optional<LoggerFiles> files_;
  LoggerReport report_;
  std::unique_ptr<LoggerNode> logger_;
  std::future<int> result_;
  std::uint64_t sent_ = 0;  // samples the peers sent
  std::unique_ptr<dds::Participant> plant_, force_sensor_, learner_, stranger_;
  std::optional<dds::Writer<msg::PlantTracePubSubType>> plant_trace_, forged_;
  std::optional<dds::Writer<msg::ForceTracePubSubType>> force_trace_;
  std::optional<dds::Writer<msg::FeedforwardProfilePubSubType>> feedforward_;
  std::optional<dds::Writer<msg::TrialSummaryPubSubType>> summary_;
  std::optional<dds::Writer<msg::TrialControlPubSubType>> control_;
  std::optional<dds::Writer<msg::ComponentStatusPubSubType>> heartbeat_;
};

TEST_F(LoggerNodeTest, WritesTheTrialsItReceivesByteForByteAsTheLoggerKernelDoes) {
  write_reference(loaded_.config, trials_, run_dir_ / "reference");
  send(trials_[1]);  // trial 1 first: the trials are written in order, whatever order they arrive in
  send(trials_[0]);
  const std::optional<int> status = finish();
  ASSERT_TRUE(status) << "the run did not end";
  EXPECT_EQ(*status, 0);
  expect_files_equal_reference(run_dir_ / "reference");
  EXPECT_EQ(to_string(report_.status), "completed");
  EXPECT_EQ(report_.recorded.trials_written, kTrials);
  EXPECT_EQ(report_.recorded.counts[kPlantTrace].received, 4u);
  EXPECT_EQ(report_.recorded.counts[kForceTrace].received, 4u);
  EXPECT_EQ(report_.recorded.counts[kControl].received, 4u);

  const YAML::Node m = metadata();
  EXPECT_EQ(m["role"].as<std::string>(), "logger");
  EXPECT_EQ(m["trials"].as<int>(), kTrials);
  EXPECT_EQ(m["steps_per_trial"].as<int>(), kSteps);
  EXPECT_EQ(m["status"].as<std::string>(), "completed");
  EXPECT_EQ(m["trials_written"].as<int>(), kTrials);
  for (const char* topic : {"plant_trace", "force_trace", "trial_control"})
    EXPECT_EQ(m["samples"][topic]["received"].as<int>(), 4) << topic;
  for (const char* topic : {"feedforward", "trial_summary"})
    EXPECT_EQ(m["samples"][topic]["received"].as<int>(), 2) << topic;
  for (const char* topic : {"plant_trace", "force_trace", "feedforward", "trial_summary", "trial_control"})
    EXPECT_EQ(m["samples"][topic]["rejected"].as<int>(), 0) << topic;
  EXPECT_EQ(m["feedforward_mismatches"].as<int>(), 0);
  EXPECT_EQ(m["intruder_samples"].as<int>(), 0);
  EXPECT_EQ(m["incomplete_trials"].size(), 0u);
  EXPECT_FALSE(m["mcap"]) << "no run.mcap without recording.mcap";
}

TEST_F(LoggerNodeTest, RejectsAStrangersAForgedANonFiniteAndALateSampleCountsThemAndNeverWritesThem) {
  write_reference(loaded_.config, trials_, run_dir_ / "reference");
  const TrialRecord& r0 = trials_[0].record;
  // A stranger's chunk for trial 0's first steps, other values: if it got in, the plant's own would conflict.
  msg::PlantTrace forged = plant_chunk(r0, 0);
  for (double& x : forged.measured()) x += 0.01;
  ASSERT_TRUE(forged_->write(forged));
  auto deadline = std::chrono::steady_clock::now() + 5s;
  while (node_->intruder_samples() < 1 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(node_->intruder_samples(), 1u) << "the stranger's chunk";
  // From the plant's own writer, before the real chunks: a NaN, another robot's, a chunk at no chunk start.
  msg::PlantTrace nan = plant_chunk(r0, 0);
  nan.measured()[7] = std::numeric_limits<double>::quiet_NaN();
  put(plant_trace_, nan);
  msg::PlantTrace other_robot = plant_chunk(r0, 0, /*robot=*/1);
  for (double& x : other_robot.true_state()) x += 0.01;
  put(plant_trace_, other_robot);
  msg::PlantTrace misplaced = plant_chunk(r0, 0);
  misplaced.step(5);
  put(plant_trace_, misplaced);
  // From the learner's: another robot's summary of trial 0 with other figures, and an infinite one.
  TrialSummary other = trials_[0].summary;
  other.f_max += 1.0;
  put(summary_, summary_sample(other, /*robot=*/1));
  other.p_bar = std::numeric_limits<double>::infinity();
  put(summary_, summary_sample(other));
  send(trials_[0]);
  ASSERT_TRUE(trials_done(1)) << "trial 0 was not written";
  // Trial 0 again, other values, once it is written: late, refused.
  msg::PlantTrace late = plant_chunk(r0, 0);
  for (double& x : late.command()) x += 1.0;
  put(plant_trace_, late);
  send(trials_[1]);
  const std::optional<int> status = finish();
  ASSERT_TRUE(status) << "the run did not end";
  EXPECT_EQ(*status, 0);
  expect_files_equal_reference(run_dir_ / "reference");
  const auto& counts = report_.recorded.counts;
  EXPECT_EQ(counts[kPlantTrace].received, 4u + 4u) << "the stranger's chunk is not this run's: not received";
  EXPECT_EQ(counts[kPlantTrace].rejected, 4u) << "NaN, another robot's, misplaced, late";
  EXPECT_EQ(counts[kSummary].received, 2u + 2u);
  EXPECT_EQ(counts[kSummary].rejected, 2u) << "another robot's, infinite";
  EXPECT_EQ(counts[kForceTrace].rejected, 0u);
  EXPECT_EQ(node_->counters().rejected.load(), 6u + 1u) << "each rejection in the heartbeat, the stranger's too";
  EXPECT_TRUE(report_.recorded.incomplete.empty());

  const YAML::Node m = metadata();
  EXPECT_EQ(m["status"].as<std::string>(), "completed");
  EXPECT_EQ(m["samples"]["plant_trace"]["rejected"].as<int>(), 4);
  EXPECT_EQ(m["samples"]["trial_summary"]["rejected"].as<int>(), 2);
  EXPECT_EQ(m["intruder_samples"].as<int>(), 1);
}

TEST_F(LoggerNodeTest, CountsTheStepsWhereTheAppliedFeedforwardIsNotTheLearnersProfile) {
  // The learner's m_0 differs from what came with the applied commands at 5 steps: counted, and the record
  // gets the learner's m_0 beside the applied u, as the kernel writes it.
  std::vector<FeedforwardProfile> profiles = {trials_[0].m, trials_[1].m};
  for (const std::size_t j : {3u, 50u, 128u, 130u, 149u}) profiles[0][j][1] += 0.5;
  write_reference(loaded_.config, trials_, run_dir_ / "reference", profiles);
  send(trials_[0], &profiles[0]);
  send(trials_[1]);
  const std::optional<int> status = finish();
  ASSERT_TRUE(status) << "the run did not end";
  EXPECT_EQ(*status, 0);
  EXPECT_EQ(report_.recorded.feedforward_mismatches, 5u);
  expect_files_equal_reference(run_dir_ / "reference");
  EXPECT_EQ(metadata()["feedforward_mismatches"].as<int>(), 5);
}

TEST_F(LoggerNodeTest, TwoDifferentChunksForTheSameStepsStopTheRunWithNothingOfTheTrialWritten) {
  put(plant_trace_, plant_chunk(trials_[0].record, 0));
  msg::PlantTrace other = plant_chunk(trials_[0].record, 0);
  other.force_true()[0] += 1.0;  // in range, finite: only the comparison with the first tells
  put(plant_trace_, other);
  send(trials_[0]);
  ASSERT_EQ(result_.wait_for(10s), std::future_status::ready) << "the conflict did not stop the run";
  try {
    result_.get();
    ADD_FAILURE() << "the run ended without an integrity error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("integrity error: plant_trace: trial 0 step 0 differs"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(report_.recorded.trials_written, 0);
  const std::string summary = read_file(run_dir_ / "run" / "summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 1) << "summary.csv holds its header only";
}

TEST_F(LoggerNodeTest, AnAbortedTrialIsLeftOutAndTheRunEndsWithAGap) {
  write_reference(loaded_.config, {trials_[0]}, run_dir_ / "reference");
  send(trials_[0]);
  put(control_, control(1, msg::TRIAL_START));
  put(control_, control(1, msg::TRIAL_ABORT, "test abort"));
  const std::optional<int> status = finish(std::chrono::seconds(LoggerKernel::kIncompleteGrace / 1s + 15));
  ASSERT_TRUE(status) << "the run did not end";
  EXPECT_EQ(*status, 1) << "a trial left out";
  expect_files_equal_reference(run_dir_ / "reference");
  const YAML::Node m = metadata();
  EXPECT_EQ(m["status"].as<std::string>(), "completed with 1 trial(s) not recorded");
  EXPECT_EQ(m["trials_written"].as<int>(), 1);
  ASSERT_EQ(m["incomplete_trials"].size(), 1u);
  EXPECT_EQ(m["incomplete_trials"][0]["trial"].as<int>(), 1);
  const std::string reason = m["incomplete_trials"][0]["reason"].as<std::string>();
  EXPECT_NE(reason.find("still incomplete 5 s after its ABORT"), std::string::npos) << reason;
  EXPECT_NE(reason.find("aborted by the learner: test abort"), std::string::npos) << reason;
}

}  // namespace
}  // namespace mrlc
