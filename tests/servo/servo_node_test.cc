// The servo's DDS adapter (components/servo/servo_node.h) driven in one process over a private domain: test
// participants stand in for the plant (joint states in, commands out) and the learner (profiles), another
// for a stranger. Checked at its ports: each command is the servo kernel's own for the same state and
// profile, bit for bit; a state waits for its trial's profile; a non-finite or out-of-workspace state, another
// robot's, a profile of the wrong length or non-finite, and a stranger's state or profile are rejected,
// counted under their reasons and never used.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "mrlc/config_loader.h"
#include "mrlc/dds/convert.h"
#include "mrlc/dds/node.h"
#include "mrlc/dds/topics.h"
#include "mrlc/kernels/servo_kernel.h"
#include "servo_node.h"

// Last (common/adapter_test.h): after Eigen, through the headers above.
#include "adapter_test.h"

namespace mrlc {
namespace {

using namespace std::chrono_literals;
using adapter_test::eventually;
constexpr const char* kToken = "servo-node-test-token";
constexpr int kSteps = 20;
constexpr const char* kNonFinite = "a non-finite value (nan or inf)";
constexpr const char* kWrongProfile = "feedforward profile of another robot or of the wrong length";

int domain() { return adapter_test::domain(205); }

Config config() {
  return load_config({std::string(MRLC_SOURCE_DIR) + "/config/seiko_tt3000.yaml"},
                     {"task.steps=" + std::to_string(kSteps), "experiment.trials=3"})
      .config;
}

/// m_k(j): a profile of N steps, different at every step and joint and for every trial.
FeedforwardProfile profile(int k, int steps = kSteps) {
  FeedforwardProfile m(static_cast<std::size_t>(steps));
  for (int j = 0; j < steps; ++j) m[static_cast<std::size_t>(j)] = Vec3(0.1 * j + k, -0.2 - k / 3.0, 0.03 * j * j);
  return m;
}

class ServoNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("MRLC_RUN_TOKEN", kToken, 1);  // the servo's run: the test's peers announce the same
    run_dir_ = std::filesystem::temp_directory_path() / ("mrlc_servo_node_test." + std::to_string(::getpid()));
    std::filesystem::create_directories(run_dir_);
    component::Options options;
    options.role = "servo";
    options.domain = domain();
    options.run_dir = run_dir_.string();
    node_ = std::make_unique<dds::Node>(options);
    servo_ = std::make_unique<ServoNode>(config_, *node_);
    plant_ = adapter_test::participant(domain(), "test_plant", "plant");
    learner_ = adapter_test::participant(domain(), "test_learner", "learner");
    stranger_ = adapter_test::participant(domain(), "test_stranger", "");
    using dds::topics::kFeedforward, dds::topics::kJointState, dds::topics::kServoCommand;
    states_.emplace(plant_->create_writer<msg::JointStatePubSubType>(dds::topic_name(0, kJointState),
                                                                     std::string(kJointState.writer_profile)));
    forged_states_.emplace(stranger_->create_writer<msg::JointStatePubSubType>(
        dds::topic_name(0, kJointState), std::string(kJointState.writer_profile)));
    profiles_.emplace(learner_->create_writer<msg::FeedforwardProfilePubSubType>(
        dds::topic_name(0, kFeedforward), std::string(kFeedforward.writer_profile)));
    forged_profiles_.emplace(stranger_->create_writer<msg::FeedforwardProfilePubSubType>(
        dds::topic_name(0, kFeedforward), std::string(kFeedforward.writer_profile)));
    command_reader_.emplace(plant_->create_reader<msg::ServoCommandPubSubType>(
        dds::topic_name(0, kServoCommand), std::string(kServoCommand.reader_profile),
        [this](const msg::ServoCommand& c, const auto&) { commands_.add(c); }));
    ASSERT_TRUE(eventually(
        [&] {
          return states_->matched_count() >= 1 && forged_states_->matched_count() >= 1 &&
                 profiles_->matched_count() >= 1 && forged_profiles_->matched_count() >= 1 &&
                 command_reader_->matched_count() >= 1;
        },
        15s))
        << "the test's endpoints did not match the servo's";
  }
  void TearDown() override {
    command_reader_.reset();
    forged_profiles_.reset();
    profiles_.reset();
    forged_states_.reset();
    states_.reset();
    servo_.reset();
    node_.reset();
    std::filesystem::remove_all(run_dir_);
  }

  static msg::JointState state(std::uint32_t trial, std::uint32_t step, const Vec6& x, std::uint32_t robot = 0) {
    msg::JointState s;
    dds::stamp(s, robot, trial, step);
    dds::from_state(x, s);
    return s;
  }
  static msg::FeedforwardProfile profile_sample(std::uint32_t trial, const FeedforwardProfile& m) {
    msg::FeedforwardProfile p;
    dds::stamp(p, 0, trial, 0);
    dds::from_profile(m, p);
    return p;
  }
  /// x_hat(j) near the reference x_d(j), off by a little that differs at every step.
  Vec6 measured(int j) const {
    Vec6 x = reference_.desired()[static_cast<std::size_t>(j)];
    for (int i = 0; i < 6; ++i) x[i] += 1e-3 * (i + 1) * (j + 1);
    return x;
  }
  bool rejected_reaches(std::uint64_t n) {
    return eventually([&] { return node_->counters().rejected.load() >= n; });
  }
  /// The next command, which must be the servo kernel's for x_hat(step) under the profile in `reference_`.
  void expect_kernels_command(std::uint32_t trial, std::uint32_t step) {
    const auto c = commands_.next(5000ms);
    ASSERT_TRUE(c) << "no command for trial " << trial << " step " << step;
    EXPECT_EQ(c->trial(), trial);
    EXPECT_EQ(c->step(), step);
    const ServoOutput want = reference_.command(static_cast<int>(step), measured(static_cast<int>(step)));
    EXPECT_EQ(dds::to_vec3(c->command()), want.command) << "u(j) is the kernel's, bit for bit";
    EXPECT_EQ(dds::to_vec3(c->feedforward()), want.feedforward) << "m(j) is the profile's, bit for bit";
  }

  const Config config_ = config();
  ServoKernel reference_{config_};
  std::filesystem::path run_dir_;
  std::unique_ptr<dds::Node> node_;
  std::unique_ptr<ServoNode> servo_;
  std::unique_ptr<dds::Participant> plant_, learner_, stranger_;
  std::optional<dds::Writer<msg::JointStatePubSubType>> states_, forged_states_;
  std::optional<dds::Writer<msg::FeedforwardProfilePubSubType>> profiles_, forged_profiles_;
  std::optional<dds::Reader<msg::ServoCommandPubSubType>> command_reader_;
  adapter_test::Arrivals<msg::ServoCommand> commands_;
};

TEST_F(ServoNodeTest, CommandsItsKernelsLawAndAStateWaitsForItsTrialsProfile) {
  ASSERT_TRUE(states_->write(state(0, 0, measured(0))));  // before m_0
  EXPECT_FALSE(commands_.next(300ms)) << "a command without the trial's profile";
  reference_.set_profile(0, profile(0));
  ASSERT_TRUE(profiles_->write(profile_sample(0, profile(0))));
  expect_kernels_command(0, 0);  // the waiting state, answered once m_0 came
  ASSERT_TRUE(states_->write(state(0, 1, measured(1))));
  expect_kernels_command(0, 1);
  ASSERT_TRUE(states_->write(state(0, kSteps, measured(kSteps))));  // x_hat(N): no command
  EXPECT_FALSE(commands_.next(300ms)) << "a command for x_hat(N)";
  EXPECT_EQ(node_->counters().received.load(), 3u);
  EXPECT_EQ(node_->counters().published.load(), 2u);
  EXPECT_EQ(node_->counters().rejected.load(), 0u);
}

TEST_F(ServoNodeTest, RejectsCountsAndNeverUsesABadOrForeignStateOrProfile) {
  reference_.set_profile(0, profile(0));
  ASSERT_TRUE(profiles_->write(profile_sample(0, profile(0))));
  ASSERT_TRUE(forged_states_->write(state(0, 0, measured(0))));  // a stranger's state
  ASSERT_TRUE(eventually([&] { return node_->intruder_samples() >= 1; })) << "the stranger's state";
  Vec6 nan = measured(0);
  nan[4] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(states_->write(state(0, 0, nan)));
  ASSERT_TRUE(rejected_reaches(2));
  EXPECT_EQ(node_->rejected_for(kNonFinite), 1u);
  Vec6 outside = measured(0);
  outside[0] = 1e3;  // far beyond the joint limits
  ASSERT_TRUE(states_->write(state(0, 0, outside)));
  ASSERT_TRUE(rejected_reaches(3));
  EXPECT_EQ(node_->rejected_for("a joint position outside the workspace (the joint limits widened by their span)"), 1u);
  ASSERT_TRUE(states_->write(state(0, 0, measured(0), /*robot=*/1)));
  ASSERT_TRUE(rejected_reaches(4));
  EXPECT_EQ(node_->rejected_for("joint state of another robot"), 1u);
  EXPECT_FALSE(commands_.next(200ms)) << "a rejected state was answered";

  // Trial 1's profile: too short, non-finite, a stranger's; none is taken, so trial 1's state waits.
  ASSERT_TRUE(profiles_->write(profile_sample(1, profile(1, kSteps - 1))));
  ASSERT_TRUE(rejected_reaches(5));
  EXPECT_EQ(node_->rejected_for(kWrongProfile), 1u);
  FeedforwardProfile bad = profile(1);
  bad[7][2] = std::numeric_limits<double>::infinity();
  ASSERT_TRUE(profiles_->write(profile_sample(1, bad)));
  ASSERT_TRUE(rejected_reaches(6));
  EXPECT_EQ(node_->rejected_for(kNonFinite), 2u);
  ASSERT_TRUE(forged_profiles_->write(profile_sample(1, FeedforwardProfile(kSteps, Vec3::Constant(1e3)))));
  ASSERT_TRUE(eventually([&] { return node_->intruder_samples() >= 2; })) << "the stranger's profile";
  ASSERT_TRUE(states_->write(state(1, 0, measured(0))));
  EXPECT_FALSE(commands_.next(300ms)) << "trial 1's state answered under a rejected profile";
  reference_.set_profile(1, profile(1));
  ASSERT_TRUE(profiles_->write(profile_sample(1, profile(1))));
  expect_kernels_command(1, 0);  // under the learner's m_1, not the stranger's
  EXPECT_EQ(node_->counters().rejected.load(), 7u) << "5 bad samples and 2 of a stranger";
  EXPECT_EQ(node_->intruder_samples(), 2u);
}

}  // namespace
}  // namespace mrlc
