// The plant's DDS adapter (components/plant/plant_node.h) driven in one process over a private domain: test
// participants stand in for the learner (START) and the servo (commands, joint states), another for a
// stranger. What the adapter adds to its kernel is checked at its ports: the lockstep protocol's refusals
// counted and never applied, a stranger's command rejected as an intrusion, a non-finite command rejected,
// and what it publishes bit for bit the plant kernel's own output.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "mrlc/config_loader.h"
#include "mrlc/dds/convert.h"
#include "mrlc/dds/node.h"
#include "mrlc/dds/topics.h"
#include "mrlc/kernels/plant_kernel.h"
#include "mrlc/plant.h"
#include "plant_node.h"

// Last (common/adapter_test.h): after Eigen, through the headers above.
#include "adapter_test.h"

namespace mrlc {
namespace {

using namespace std::chrono_literals;
using adapter_test::eventually;
constexpr const char* kToken = "plant-node-test-token";
constexpr int kSteps = 20;

int domain() { return adapter_test::domain(173); }

Config config() {
  Config c = load_config({std::string(MRLC_SOURCE_DIR) + "/config/seiko_tt3000.yaml"},
                         {"task.steps=" + std::to_string(kSteps), "experiment.trials=3"})
                 .config;
  return c;
}

/// A participant of the test, announcing `role` with the run's token (or nothing: a stranger).
std::unique_ptr<dds::Participant> participant(const std::string& name, const std::string& role) {
  return adapter_test::participant(domain(), name, role);
}

/// The analytic engine that reports a fault from its `fault_at`-th period on (as MuJoCo's warnings do).
class FaultingEngine final : public PhysicsEngine {
 public:
  FaultingEngine(const Config& config, int fault_at)
      : plant_(config.plant, config.surface, config.task.control_period_s()), fault_at_(fault_at) {}
  void reset(const Vec6& x0, double surface_height) override {
    plant_.reset(x0, surface_height);
    periods_ = 0;
  }
  void step(const Vec3& command, const Vec3& fluctuation) override {
    plant_.step(command, fluctuation);
    ++periods_;
  }
  const Vec6& state() const override { return plant_.state(); }
  Vec3 contact_force() const override { return plant_.contact_force(); }
  std::string fault() const override { return periods_ >= fault_at_ ? "a test fault" : ""; }
  const char* name() const override { return "faulting"; }
  std::unique_ptr<PhysicsEngine> clone() const override { return std::make_unique<FaultingEngine>(*this); }

 private:
  Plant plant_;
  int fault_at_;
  int periods_ = 0;
};

class PlantNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("MRLC_RUN_TOKEN", kToken, 1);  // the plant's run: the test's peers announce the same
    run_dir_ = std::filesystem::temp_directory_path() / ("mrlc_plant_node_test." + std::to_string(::getpid()));
    std::filesystem::create_directories(run_dir_);
    component::Options options;
    options.role = "plant";
    options.domain = domain();
    options.run_dir = run_dir_.string();
    node_ = std::make_unique<dds::Node>(options);
    plant_ = std::make_unique<PlantNode>(config_, *node_, make_engine());
    learner_ = participant("test_learner", "learner");
    servo_ = participant("test_servo", "servo");
    stranger_ = participant("test_stranger", "");
    control_.emplace(learner_->create_writer<msg::TrialControlPubSubType>(
        dds::topic_name(0, dds::topics::kTrialControl), std::string(dds::topics::kTrialControl.writer_profile)));
    command_.emplace(servo_->create_writer<msg::ServoCommandPubSubType>(
        dds::topic_name(0, dds::topics::kServoCommand), std::string(dds::topics::kServoCommand.writer_profile)));
    forged_.emplace(stranger_->create_writer<msg::ServoCommandPubSubType>(
        dds::topic_name(0, dds::topics::kServoCommand), std::string(dds::topics::kServoCommand.writer_profile)));
    joint_states_.emplace(servo_->create_reader<msg::JointStatePubSubType>(
        dds::topic_name(0, dds::topics::kJointState), std::string(dds::topics::kJointState.reader_profile),
        [this](const msg::JointState& s, const auto&) { states_.add(s); }));
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    while (control_->matched_count() < 1 || command_->matched_count() < 1 || forged_->matched_count() < 1 ||
           joint_states_->matched_count() < 1) {
      ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the test's endpoints did not match the plant's";
      std::this_thread::sleep_for(10ms);
    }
  }
  /// The engine under the plant: the analytic one, or a test's own.
  virtual std::unique_ptr<PhysicsEngine> make_engine() const {
    return std::make_unique<Plant>(config_.plant, config_.surface, config_.task.control_period_s());
  }
  void TearDown() override {
    joint_states_.reset();
    forged_.reset();
    command_.reset();
    control_.reset();
    plant_.reset();
    node_.reset();
    std::filesystem::remove_all(run_dir_);
  }

  void start(std::uint32_t trial, std::uint32_t steps = kSteps) {
    msg::TrialControl c;
    c.robot_id(0), c.trial(trial), c.step(0);
    c.command(msg::TRIAL_START);
    c.num_steps(steps);
    ASSERT_TRUE(control_->write(c));
  }
  static msg::ServoCommand command(std::uint32_t trial, std::uint32_t step, const Vec3& u) {
    msg::ServoCommand c;
    c.robot_id(0), c.trial(trial), c.step(step);
    c.command({u[0], u[1], u[2]});
    c.feedforward({0.0, 0.0, 0.0});
    return c;
  }
  /// Waits until the plant has counted `n` rejections, at most 5 s.
  bool rejected_reaches(std::uint64_t n) {
    return eventually([&] { return node_->counters().rejected.load() >= n; });
  }

  const Config config_ = config();
  std::filesystem::path run_dir_;
  std::unique_ptr<dds::Node> node_;
  std::unique_ptr<PlantNode> plant_;
  std::unique_ptr<dds::Participant> learner_, servo_, stranger_;
  std::optional<dds::Writer<msg::TrialControlPubSubType>> control_;
  std::optional<dds::Writer<msg::ServoCommandPubSubType>> command_, forged_;
  std::optional<dds::Reader<msg::JointStatePubSubType>> joint_states_;
  adapter_test::Arrivals<msg::JointState> states_;
};

TEST_F(PlantNodeTest, PublishesItsKernelsStepsAndTakesOnlyTheCommandItWaitsForFromTheServo) {
  PlantKernel reference(config_);
  start(0);
  const auto first = states_.next(5000ms);
  ASSERT_TRUE(first) << "no joint state after START(0)";
  EXPECT_EQ(first->trial(), 0u);
  EXPECT_EQ(first->step(), 0u);
  EXPECT_EQ(dds::to_state(*first), reference.start_trial(0).measured) << "x_hat(0) is the kernel's, bit for bit";

  const Vec3 u(12.0, -1.5, 0.25);
  ASSERT_TRUE(command_->write(command(0, 1, u)));  // a step early
  ASSERT_TRUE(rejected_reaches(1)) << "the early command was not counted as rejected";
  ASSERT_TRUE(forged_->write(command(0, 0, Vec3::Constant(1e3))));  // the awaited step, from a stranger
  eventually([&] { return node_->intruder_samples() >= 1; });
  EXPECT_EQ(node_->intruder_samples(), 1u) << "the stranger's command";
  Vec3 nan = u;
  nan[1] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(command_->write(command(0, 0, nan)));
  ASSERT_TRUE(rejected_reaches(3)) << "the NaN command was not counted as rejected";
  EXPECT_FALSE(states_.next(200ms)) << "a refused command advanced the plant";

  ASSERT_TRUE(command_->write(command(0, 0, u)));
  const auto second = states_.next(5000ms);
  ASSERT_TRUE(second) << "the awaited command did not advance the plant";
  EXPECT_EQ(second->step(), 1u);
  EXPECT_EQ(dds::to_state(*second), reference.step(u).measured) << "x_hat(1) under u, not under a forged command";
}

TEST_F(PlantNodeTest, RefusesAStartItCannotFollowAndCountsIt) {
  start(0, kSteps + 1);  // another length
  ASSERT_TRUE(rejected_reaches(1));
  start(3);  // beyond the 3 trials
  ASSERT_TRUE(rejected_reaches(2));
  EXPECT_FALSE(states_.next(200ms)) << "a refused START reset the plant";
  start(1);
  ASSERT_TRUE(states_.next(5000ms)) << "START(1): trial 0 may be skipped";
  start(2);  // during trial 1
  ASSERT_TRUE(rejected_reaches(3));
  EXPECT_FALSE(states_.next(200ms)) << "a START during a trial reset the plant";
}

}  // namespace
}  // namespace mrlc

namespace mrlc {
namespace {

class PlantNodeFaultTest : public PlantNodeTest {
 protected:
  std::unique_ptr<PhysicsEngine> make_engine() const override { return std::make_unique<FaultingEngine>(config_, 3); }
};

TEST_F(PlantNodeFaultTest, AnEngineFaultStopsThePlantBeforeItPublishesThatStep) {
  start(0);
  for (std::uint32_t j = 0; j < 3; ++j) {
    const auto state = states_.next(5000ms);
    ASSERT_TRUE(state) << "no joint state of step " << j;
    ASSERT_EQ(state->step(), j);
    ASSERT_TRUE(command_->write(command(0, j, Vec3(1.0, 0.0, 0.0))));
  }
  // The third period faults: the plant fails, and x(3) is never published.
  ASSERT_TRUE(eventually([&] { return node_->failed(); })) << "the engine's fault did not stop the plant";
  EXPECT_FALSE(states_.next(500ms)) << "a state of the faulted step was published";
}

}  // namespace
}  // namespace mrlc
