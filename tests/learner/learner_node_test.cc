// The learner's DDS adapter (components/learner/learner_node.h) driven in one process over a private domain:
// its run() in a thread, test participants standing in for the plant, the servo, the force sensor and the
// logger (heartbeats, traces in; profiles, trial control and summaries out), another for a stranger.
// Checked at its ports: the START sequence (m_k and START(k) once every role is READY, END(k) after the
// summary, START(k + 1) only once the logger reports trial k recorded); a forged or incomplete trace (another
// trial's chunk, a non-finite value, a chunk one step short, a stranger's) rejected, counted under its
// reason and never used; a trial not finished while a chunk is missing; the summary and the next profile
// the learner kernel's own for the same chunks, bit for bit, and the committed state the last of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "learner_node.h"
#include "mrlc/config_loader.h"
#include "mrlc/dds/convert.h"
#include "mrlc/dds/node.h"
#include "mrlc/dds/topics.h"
#include "mrlc/dds/trace.h"
#include "mrlc/kernels/learner_kernel.h"
#include "mrlc/run_files.h"

// Last (common/adapter_test.h): after Eigen, through the headers above.
#include "adapter_test.h"

namespace mrlc {
namespace {

using namespace std::chrono_literals;
using adapter_test::eventually;
constexpr const char* kToken = "learner-node-test-token";
constexpr int kSteps = 150;  // a trial's 151 states in two chunks, 128 + 23 steps
constexpr int kLast = 128;   // the second chunk's first step
constexpr int kTrials = 2;

int domain() { return adapter_test::domain(207); }

Config config() {
  return load_config({std::string(MRLC_SOURCE_DIR) + "/config/seiko_tt3000.yaml"},
                     {"task.steps=" + std::to_string(kSteps), "experiment.trials=" + std::to_string(kTrials)})
      .config;
}

/// What the test's plant and force sensor report of step j of trial k: near x_d(j), in contact over a middle
/// stretch, different at every step and trial.
struct Trace {
  const std::vector<Vec6>& desired;
  Vec6 measured(int k, int j) const {
    Vec6 x = desired[static_cast<std::size_t>(j)];
    for (int i = 0; i < 6; ++i) x[i] += 1e-4 * (i + 1) * (j % 17) / (k + 1.0);
    return x;
  }
  Vec3 force_true(int k, int j) const { return Vec3(j > 40 && j < 110 ? 5.0 + 0.01 * j + k : 0.0, 0.0, 0.0); }
  Vec3 force_measured(int k, int j) const { return force_true(k, j) + Vec3(1e-3 * (j % 5), -2e-3, 3e-4 * k); }

  msg::PlantTrace plant_chunk(int k, int first) const {
    msg::PlantTrace chunk;
    dds::start_chunk(chunk, 0, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(first));
    for (int r = 0; r < dds::chunk_states(first, kSteps); ++r)
      dds::append_state(chunk, measured(k, first + r), measured(k, first + r), force_true(k, first + r));
    for (int r = 0; r < dds::chunk_commands(first, kSteps); ++r)
      dds::append_command(chunk, Vec3::Zero(), Vec3::Zero(), false);
    return chunk;
  }
  msg::ForceTrace force_chunk(int k, int first) const {
    msg::ForceTrace chunk;
    dds::start_chunk(chunk, 0, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(first));
    for (int r = 0; r < dds::chunk_states(first, kSteps); ++r) dds::append_force(chunk, force_measured(k, first + r));
    return chunk;
  }
};

class LearnerNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("MRLC_RUN_TOKEN", kToken, 1);  // the learner's run: the test's peers announce the same
    run_dir_ = std::filesystem::temp_directory_path() / ("mrlc_learner_node_test." + std::to_string(::getpid()));
    std::filesystem::create_directories(run_dir_);
    component::Options options;
    options.role = "learner";
    options.domain = domain();
    options.run_dir = run_dir_.string();
    options.peer_timeout_s = 20;
    node_ = std::make_unique<dds::Node>(options);
    learner_ = std::make_unique<LearnerNode>(config_, *node_);
    status_.reserve(4);
    for (const char* role : {"plant", "servo", "force_sensor", "logger"}) {
      peers_.push_back(adapter_test::participant(domain(), std::string("test_") + role, role));
      status_.emplace_back(peers_.back()->create_writer<msg::ComponentStatusPubSubType>(
          dds::status_topic_name(0, role), std::string(dds::topics::kStatus.writer_profile)));
    }
    stranger_ = adapter_test::participant(domain(), "test_stranger", "");
    dds::Participant &plant = *peers_[0], &servo = *peers_[1], &sensor = *peers_[2], &logger = *peers_[3];
    using dds::topics::kFeedforward, dds::topics::kForceTrace, dds::topics::kPlantTrace, dds::topics::kTrialControl,
        dds::topics::kTrialSummary;
    plant_trace_.emplace(plant.create_writer<msg::PlantTracePubSubType>(dds::topic_name(0, kPlantTrace),
                                                                        std::string(kPlantTrace.writer_profile)));
    force_trace_.emplace(sensor.create_writer<msg::ForceTracePubSubType>(dds::topic_name(0, kForceTrace),
                                                                         std::string(kForceTrace.writer_profile)));
    forged_plant_trace_.emplace(stranger_->create_writer<msg::PlantTracePubSubType>(
        dds::topic_name(0, kPlantTrace), std::string(kPlantTrace.writer_profile)));
    forged_force_trace_.emplace(stranger_->create_writer<msg::ForceTracePubSubType>(
        dds::topic_name(0, kForceTrace), std::string(kForceTrace.writer_profile)));
    // The plant and the servo read what they need for READY; the logger's readers are the test's eyes.
    plant_control_.emplace(plant.create_reader<msg::TrialControlPubSubType>(dds::topic_name(0, kTrialControl),
                                                                            std::string(kTrialControl.reader_profile)));
    servo_profile_.emplace(servo.create_reader<msg::FeedforwardProfilePubSubType>(
        dds::topic_name(0, kFeedforward), std::string(kFeedforward.reader_profile)));
    profiles_reader_.emplace(logger.create_reader<msg::FeedforwardProfilePubSubType>(
        dds::topic_name(0, kFeedforward), std::string(kFeedforward.reader_profile),
        [this](const msg::FeedforwardProfile& p, const auto&) { profiles_.add(p); }));
    control_reader_.emplace(logger.create_reader<msg::TrialControlPubSubType>(
        dds::topic_name(0, kTrialControl), std::string(kTrialControl.reader_profile),
        [this](const msg::TrialControl& c, const auto&) { controls_.add(c); }));
    summary_reader_.emplace(logger.create_reader<msg::TrialSummaryPubSubType>(
        dds::topic_name(0, kTrialSummary), std::string(kTrialSummary.reader_profile),
        [this](const msg::TrialSummary& s, const auto&) { summaries_.add(s); }));
    ASSERT_TRUE(eventually(
        [&] {
          return plant_trace_->matched_count() >= 1 && force_trace_->matched_count() >= 1 &&
                 forged_plant_trace_->matched_count() >= 1 && forged_force_trace_->matched_count() >= 1 &&
                 control_reader_->matched_count() >= 1 && summary_reader_->matched_count() >= 1 &&
                 profiles_reader_->matched_count() >= 1 &&
                 std::all_of(status_.begin(), status_.end(), [](const auto& w) { return w.matched_count() >= 1; });
        },
        15s))
        << "the test's endpoints did not match the learner's";
    run_ = std::async(std::launch::async, [this] { return learner_->run(); });
  }
  void TearDown() override {
    if (run_.valid()) {
      if (run_.wait_for(0s) != std::future_status::ready) component::request_stop();  // a test that failed
      try {
        run_.get();
      } catch (const std::exception& e) {
        ADD_FAILURE() << "the learner threw: " << e.what();
      }
    }
    summary_reader_.reset(), control_reader_.reset(), profiles_reader_.reset();
    servo_profile_.reset(), plant_control_.reset();
    forged_force_trace_.reset(), forged_plant_trace_.reset(), force_trace_.reset(), plant_trace_.reset();
    status_.clear();
    learner_.reset();
    node_.reset();
    std::filesystem::remove_all(run_dir_);
  }

  /// Every peer's heartbeat: READY, the logger's with the trials it has recorded.
  void beat(int logger_recorded) {
    const char* roles[] = {"plant", "servo", "force_sensor", "logger"};
    for (std::size_t i = 0; i < status_.size(); ++i) {
      msg::ComponentStatus s;
      s.robot_id(0);
      s.role(roles[i]);
      s.state(msg::COMPONENT_READY);
      s.trial(i == 3 ? static_cast<std::uint32_t>(logger_recorded) : 0u);
      ASSERT_TRUE(status_[i].write(s));
    }
  }
  /// START(k) and m_k, which must be the reference kernel's.
  void expect_start(int k) {
    const auto start = controls_.next(10000ms);
    ASSERT_TRUE(start) << "no START(" << k << ")";
    EXPECT_EQ(start->command(), msg::TRIAL_START);
    EXPECT_EQ(start->trial(), static_cast<std::uint32_t>(k));
    EXPECT_EQ(start->num_steps(), static_cast<std::uint32_t>(kSteps));
    const auto m = profiles_.next(5000ms);
    ASSERT_TRUE(m) << "no m_" << k;
    EXPECT_EQ(m->trial(), static_cast<std::uint32_t>(k));
    FeedforwardProfile got;
    dds::to_profile(*m, got);
    EXPECT_EQ(got, reference_.start_trial()) << "m_" << k << " is the kernel's, bit for bit";
  }
  /// The chunks of trial k as the plant and the force sensor send them, into the reference kernel too.
  void send(int k, int first, bool plant = true, bool force = true) {
    if (plant) {
      const msg::PlantTrace c = trace_.plant_chunk(k, first);
      ASSERT_TRUE(plant_trace_->write(c));
      ASSERT_EQ(dds::add_chunk(c, reference_.assembler(), false), TrialAssembler::Verdict::kAccepted);
    }
    if (force) {
      const msg::ForceTrace c = trace_.force_chunk(k, first);
      ASSERT_TRUE(force_trace_->write(c));
      ASSERT_EQ(dds::add_chunk(c, reference_.assembler()), TrialAssembler::Verdict::kAccepted);
    }
  }
  /// The summary of trial k and END(k), which must be the reference kernel's; m_{k+1} into `next`.
  void expect_end(int k, FeedforwardProfile& next) {
    const LearnerOutcome want = reference_.finish_trial();
    ASSERT_FALSE(want.refused);
    next = *want.next;
    const auto summary = summaries_.next(10000ms);
    ASSERT_TRUE(summary) << "no summary of trial " << k;
    EXPECT_EQ(summary->trial(), static_cast<std::uint32_t>(k));
    EXPECT_EQ(dds::to_summary(*summary), want.summary) << "the summary is the kernel's, bit for bit";
    const auto end = controls_.next(5000ms);
    ASSERT_TRUE(end) << "no END(" << k << ")";
    EXPECT_EQ(end->command(), msg::TRIAL_END);
    EXPECT_EQ(end->trial(), static_cast<std::uint32_t>(k));
  }
  bool rejected_reaches(std::uint64_t n) {
    return eventually([&] { return node_->counters().rejected.load() >= n; });
  }

  const Config config_ = config();
  LearnerKernel reference_{config_};
  const Trace trace_{reference_.desired()};
  std::filesystem::path run_dir_;
  std::unique_ptr<dds::Node> node_;
  std::unique_ptr<LearnerNode> learner_;
  std::vector<std::unique_ptr<dds::Participant>> peers_;  // plant, servo, force_sensor, logger
  std::unique_ptr<dds::Participant> stranger_;
  std::vector<dds::Writer<msg::ComponentStatusPubSubType>> status_;
  std::optional<dds::Writer<msg::PlantTracePubSubType>> plant_trace_, forged_plant_trace_;
  std::optional<dds::Writer<msg::ForceTracePubSubType>> force_trace_, forged_force_trace_;
  std::optional<dds::Reader<msg::TrialControlPubSubType>> plant_control_, control_reader_;
  std::optional<dds::Reader<msg::FeedforwardProfilePubSubType>> servo_profile_, profiles_reader_;
  std::optional<dds::Reader<msg::TrialSummaryPubSubType>> summary_reader_;
  adapter_test::Arrivals<msg::FeedforwardProfile> profiles_;
  adapter_test::Arrivals<msg::TrialControl> controls_;
  adapter_test::Arrivals<msg::TrialSummary> summaries_;
  std::future<int> run_;
};

TEST_F(LearnerNodeTest, RunsTheTrialsAsItsKernelAndStartsEachOnceTheLoggerRecordedTheLast) {
  EXPECT_FALSE(controls_.next(300ms)) << "START before every role said READY";
  beat(0);
  expect_start(0);
  send(0, 0);
  send(0, kLast, true, false);
  EXPECT_FALSE(summaries_.next(300ms)) << "trial 0 finished with its last force chunk missing";
  send(0, kLast, false, true);
  FeedforwardProfile m1, m2;
  expect_end(0, m1);
  EXPECT_FALSE(controls_.next(300ms)) << "START(1) before the logger recorded trial 0";
  beat(1);
  expect_start(1);
  EXPECT_EQ(reference_.profile(), m1);
  send(1, 0);
  send(1, kLast);
  expect_end(1, m2);
  beat(2);
  ASSERT_EQ(run_.wait_for(20s), std::future_status::ready) << "the learner did not end after the last trial";
  EXPECT_EQ(run_.get(), 0);
  LearnerState saved;
  ASSERT_TRUE(saved.load(run_dir_)) << "no committed state";
  EXPECT_EQ(saved.next_trial, kTrials);
  EXPECT_EQ(saved.feedforward, m2) << "the committed m_2 is the kernel's, bit for bit";
  EXPECT_EQ(node_->counters().rejected.load(), 0u);
  EXPECT_TRUE(std::filesystem::exists(run_dir_ / "learner_timing.yaml"));
}

TEST_F(LearnerNodeTest, RejectsCountsAndNeverUsesAForgedOrIncompleteTrace) {
  beat(0);
  expect_start(0);
  // Each would be accepted for trial 0 if it were not caught: the learner's result would then differ.
  msg::PlantTrace forged = trace_.plant_chunk(0, 0);
  forged.force_true()[3] = 50.0;
  ASSERT_TRUE(forged_plant_trace_->write(forged));
  msg::ForceTrace forged_force = trace_.force_chunk(0, 0);
  forged_force.force()[0] = 50.0;
  ASSERT_TRUE(forged_force_trace_->write(forged_force));
  ASSERT_TRUE(eventually([&] { return node_->intruder_samples() >= 2; })) << "the stranger's chunks";
  ASSERT_TRUE(plant_trace_->write(trace_.plant_chunk(1, 0)));  // another trial's
  ASSERT_TRUE(rejected_reaches(3));
  EXPECT_EQ(node_->rejected_for("not the trial being assembled"), 1u);
  msg::ForceTrace nan = trace_.force_chunk(0, 0);
  nan.force()[7] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(force_trace_->write(nan));
  ASSERT_TRUE(rejected_reaches(4));
  EXPECT_EQ(node_->rejected_for("a non-finite value (nan or inf)"), 1u);
  msg::ForceTrace short_chunk = trace_.force_chunk(0, kLast);
  short_chunk.force().resize(short_chunk.force().size() - 3);
  ASSERT_TRUE(force_trace_->write(short_chunk));
  ASSERT_TRUE(rejected_reaches(5));
  EXPECT_EQ(node_->rejected_for("force sequence of the wrong length for the chunk"), 1u);
  msg::PlantTrace other_robot = trace_.plant_chunk(0, kLast);
  other_robot.robot_id(1);
  ASSERT_TRUE(plant_trace_->write(other_robot));
  ASSERT_TRUE(rejected_reaches(6));
  EXPECT_EQ(node_->rejected_for("chunk of another robot"), 1u);

  send(0, 0);
  send(0, kLast);
  FeedforwardProfile m1;
  expect_end(0, m1);  // the summary of the run's chunks only: no forged or rejected one entered it
  beat(1);
  expect_start(1);  // m_1 is the kernel's for the same chunks
  EXPECT_EQ(node_->counters().rejected.load(), 6u) << "4 bad chunks and 2 of a stranger";
  EXPECT_EQ(node_->intruder_samples(), 2u);
}

}  // namespace
}  // namespace mrlc
