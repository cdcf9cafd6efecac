// The force sensor's DDS adapter (components/force_sensor/force_sensor_node.h) driven in one process over a
// private domain: test participants stand in for the plant (plant_trace in) and the learner (force_trace and
// force out), another for a stranger. Checked at its ports, for the configured noise chain
// (mrlc_force_sensor) and a replayed noise trace (mrlc_force_replay --trace): each force_trace chunk and each
// force sample is its kernel's own measurement of the same true forces, bit for bit; a stranger's chunk, a
// non-finite, incomplete or other robot's chunk, a repeat and a chunk out of order are rejected, counted under
// their reasons and never measured; a differing repeat is an integrity error that fails the role.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "force_sensor_node.h"
#include "mrlc/config_loader.h"
#include "mrlc/dds/convert.h"
#include "mrlc/dds/node.h"
#include "mrlc/dds/topics.h"
#include "mrlc/dds/trace.h"
#include "mrlc/kernels/force_sensor_kernel.h"
#include "replayed_noise.h"

// Last (common/adapter_test.h): after Eigen, through the headers above.
#include "adapter_test.h"

namespace mrlc {
namespace {

using namespace std::chrono_literals;
using adapter_test::eventually;
constexpr const char* kToken = "force-sensor-node-test-token";
constexpr int kSteps = 150;  // a trial's 151 states in two chunks, 128 + 23 steps
constexpr int kLast = 128;   // the second chunk's first step

int domain() { return adapter_test::domain(206); }

/// The robot with the paper's noise chain (uniform, 0.1 N): f_hat differs from f.
Config config() {
  return load_config({std::string(MRLC_SOURCE_DIR) + "/config/seiko_tt3000.yaml",
                      std::string(MRLC_SOURCE_DIR) + "/config/scenarios/paper.yaml"},
                     {"task.steps=" + std::to_string(kSteps), "experiment.trials=3"})
      .config;
}

/// The true contact force of (k, j): different at every step, joint and trial.
Vec3 true_force(int k, int j) { return Vec3(10.0 + j / 7.0 + k, -0.5 * j, 0.25 + k / 3.0); }

/// Trial k's plant_trace chunk from step `first`: mid-workspace states and the true forces `force(k, j)`.
template <class Force>
msg::PlantTrace plant_chunk(const Config& config, int k, int first, Force&& force, std::uint32_t robot = 0) {
  Vec6 x = Vec6::Zero();
  x.head<3>() = 0.5 * (config.plant.joint_lower + config.plant.joint_upper);
  msg::PlantTrace chunk;
  dds::start_chunk(chunk, robot, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(first));
  for (int r = 0; r < dds::chunk_states(first, kSteps); ++r) dds::append_state(chunk, x, x, force(k, first + r));
  for (int r = 0; r < dds::chunk_commands(first, kSteps); ++r)
    dds::append_command(chunk, Vec3::Zero(), Vec3::Zero(), false);
  return chunk;
}
msg::PlantTrace plant_chunk(const Config& config, int k, int first) {
  return plant_chunk(config, k, first, true_force);
}

/// The forces of a force_trace chunk, row by row.
std::vector<Vec3> forces(const msg::ForceTrace& chunk) {
  std::vector<Vec3> f;
  for (std::size_t r = 0; 3 * r + 2 < chunk.force().size(); ++r)
    f.emplace_back(chunk.force()[3 * r], chunk.force()[3 * r + 1], chunk.force()[3 * r + 2]);
  return f;
}

/// The adapter under test, with the test's plant, learner and stranger; NoiseModel is the sensor's noise.
template <class NoiseModel>
class ForceSensorNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("MRLC_RUN_TOKEN", kToken, 1);  // the sensor's run: the test's peers announce the same
    run_dir_ = std::filesystem::temp_directory_path() / ("mrlc_force_sensor_node_test." + std::to_string(::getpid()));
    std::filesystem::create_directories(run_dir_);
    component::Options options;
    options.role = "force_sensor";
    options.domain = domain();
    options.run_dir = run_dir_.string();
    node_ = std::make_unique<dds::Node>(options);
    plant_ = adapter_test::participant(domain(), "test_plant", "plant");
    learner_ = adapter_test::participant(domain(), "test_learner", "learner");
    stranger_ = adapter_test::participant(domain(), "test_stranger", "");
    using dds::topics::kForce, dds::topics::kForceTrace, dds::topics::kPlantTrace;
    chunks_.emplace(plant_->create_writer<msg::PlantTracePubSubType>(dds::topic_name(0, kPlantTrace),
                                                                     std::string(kPlantTrace.writer_profile)));
    forged_.emplace(stranger_->create_writer<msg::PlantTracePubSubType>(dds::topic_name(0, kPlantTrace),
                                                                        std::string(kPlantTrace.writer_profile)));
    trace_reader_.emplace(learner_->create_reader<msg::ForceTracePubSubType>(
        dds::topic_name(0, kForceTrace), std::string(kForceTrace.reader_profile),
        [this](const msg::ForceTrace& c, const auto&) { traces_.add(c); }));
    force_reader_.emplace(learner_->create_reader<msg::ForceMeasurementPubSubType>(
        dds::topic_name(0, kForce), std::string(kForce.reader_profile),
        [this](const msg::ForceMeasurement& f, const auto&) { forces_.add(f); }));
  }
  /// The sensor on `noise`, and a kernel on a copy of it, the reference.
  void start(const NoiseModel& noise) {
    reference_.emplace(noise, kSteps);
    sensor_ = std::make_unique<ForceSensorNode<NoiseModel>>(noise, config_, *node_);
    ASSERT_TRUE(eventually(
        [&] {
          return chunks_->matched_count() >= 1 && forged_->matched_count() >= 1 &&
                 trace_reader_->matched_count() >= 1 && force_reader_->matched_count() >= 1;
        },
        15s))
        << "the test's endpoints did not match the sensor's";
  }
  void TearDown() override {
    force_reader_.reset();
    trace_reader_.reset();
    forged_.reset();
    chunks_.reset();
    sensor_.reset();
    node_.reset();
    std::filesystem::remove_all(run_dir_);
  }

  bool rejected_reaches(std::uint64_t n) {
    return eventually([&] { return node_->counters().rejected.load() >= n; });
  }
  /// Sends trial k's chunk from `first` as the plant; the sensor's force_trace chunk and force samples must
  /// be the reference kernel's measurement of it, bit for bit. Returns the measured forces.
  std::vector<Vec3> expect_measured(int k, int first) {
    const msg::PlantTrace in = plant_chunk(config_, k, first);
    EXPECT_TRUE(chunks_->write(in));
    const int n = dds::chunk_states(first, kSteps);
    std::vector<Vec3> f(static_cast<std::size_t>(n)), want(f.size());
    for (int r = 0; r < n; ++r) f[static_cast<std::size_t>(r)] = true_force(k, first + r);
    EXPECT_EQ(reference_->measure(k, first, f.data(), n, want.data()), ForceSensorRefusal::kNone);
    const auto out = traces_.next(5000ms);
    if (!out) {
      ADD_FAILURE() << "no force_trace chunk for trial " << k << " step " << first;
      return {};
    }
    EXPECT_EQ(out->trial(), static_cast<std::uint32_t>(k));
    EXPECT_EQ(out->step(), static_cast<std::uint32_t>(first));
    EXPECT_EQ(forces(*out), want) << "f_hat is the kernel's, bit for bit";
    for (int r = 0; r < n; ++r) {
      const auto one = forces_.next(5000ms);
      if (!one) {
        ADD_FAILURE() << "force sample " << r << " of the chunk missing";
        break;
      }
      EXPECT_EQ(one->step(), static_cast<std::uint32_t>(first + r));
      EXPECT_EQ(dds::to_vec3(one->force()), want[static_cast<std::size_t>(r)]);
    }
    return want;
  }
  void expect_nothing_measured() {
    EXPECT_FALSE(traces_.next(200ms)) << "a rejected chunk was measured";
    EXPECT_FALSE(forces_.next(0ms));
  }

  const Config config_ = config();
  std::filesystem::path run_dir_;
  std::unique_ptr<dds::Node> node_;
  std::optional<ForceSensorKernel<NoiseModel>> reference_;
  std::unique_ptr<ForceSensorNode<NoiseModel>> sensor_;
  std::unique_ptr<dds::Participant> plant_, learner_, stranger_;
  std::optional<dds::Writer<msg::PlantTracePubSubType>> chunks_, forged_;
  std::optional<dds::Reader<msg::ForceTracePubSubType>> trace_reader_;
  std::optional<dds::Reader<msg::ForceMeasurementPubSubType>> force_reader_;
  adapter_test::Arrivals<msg::ForceTrace> traces_;
  adapter_test::Arrivals<msg::ForceMeasurement> forces_;
};

using ConfiguredSensorTest = ForceSensorNodeTest<ConfiguredForceNoise>;
using ReplayedSensorTest = ForceSensorNodeTest<force_replay::ReplayedNoise>;

TEST_F(ConfiguredSensorTest, MeasuresAsItsKernelAndRejectsWhatItMustNotMeasure) {
  start(ConfiguredForceNoise(config_));
  // A stranger's first chunk of trial 0: measured, it would start the trial's noise streams.
  ASSERT_TRUE(forged_->write(plant_chunk(config_, 0, 0, [](int, int) { return Vec3(1e3, 1e3, 1e3); })));
  ASSERT_TRUE(eventually([&] { return node_->intruder_samples() >= 1; })) << "the stranger's chunk";
  expect_nothing_measured();
  const std::vector<Vec3> first = expect_measured(0, 0);
  ASSERT_FALSE(first.empty());
  EXPECT_NE(first[5], true_force(0, 5)) << "the paper's noise chain: f_hat is not f";

  std::uint64_t rejected = 1;
  const auto expect_rejected = [&](const msg::PlantTrace& chunk, const char* why) {
    ASSERT_TRUE(chunks_->write(chunk));
    ASSERT_TRUE(rejected_reaches(++rejected)) << why;
    EXPECT_EQ(node_->rejected_for(why), 1u) << why;
    expect_nothing_measured();
  };
  expect_rejected(plant_chunk(config_, 0, kLast,
                              [](int k, int j) {
                                return j == kLast + 3 ? Vec3(0.0, std::numeric_limits<double>::quiet_NaN(), 0.0)
                                                      : true_force(k, j);
                              }),
                  "a non-finite value (nan or inf)");
  msg::PlantTrace incomplete = plant_chunk(config_, 0, kLast);
  incomplete.force_true().resize(incomplete.force_true().size() - 3);  // one state short
  expect_rejected(incomplete, "state sequences of the wrong length for the chunk");
  expect_rejected(plant_chunk(config_, 0, kLast, true_force, /*robot=*/1), "chunk of another robot");
  expect_rejected(plant_chunk(config_, 0, 0), "a repeat of steps already measured");
  expect_rejected(plant_chunk(config_, 1, kLast), "plant trace chunk out of order");
  expect_measured(0, kLast);  // the trial's last chunk, as the kernel measures it after the first
  EXPECT_EQ(node_->counters().rejected.load(), rejected);
  EXPECT_EQ(node_->intruder_samples(), 1u);
  EXPECT_FALSE(node_->failed());
}

TEST_F(ReplayedSensorTest, MeasuresAsItsKernelWithARecordedNoiseTrace) {
  const std::string path = (run_dir_ / "noise.csv").string();
  {
    std::ofstream csv(path);
    csv << "n1,n2,n3\n0.5,-1,0.125\n-0.25,2,0.3\n1e-3,0,-7\n";
  }
  start(force_replay::ReplayedNoise(path, kSteps));
  const std::vector<Vec3> first = expect_measured(0, 0);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first[1], true_force(0, 1) + Vec3(-0.25, 2, 0.3)) << "f_hat = f + the trace's row j";
  expect_measured(0, kLast);
  expect_measured(1, 0);  // trial 1 starts at row N + 1 of the trace (mod 3 rows)
  EXPECT_EQ(node_->counters().rejected.load(), 0u);
}

TEST_F(ConfiguredSensorTest, ADifferingRepeatIsAnIntegrityErrorAndFailsTheRole) {
  start(ConfiguredForceNoise(config_));
  expect_measured(0, 0);
  ASSERT_TRUE(chunks_->write(plant_chunk(config_, 0, 0, [](int k, int j) { return Vec3(2.0 * true_force(k, j)); })));
  ASSERT_TRUE(eventually([&] { return node_->failed(); })) << "two writers of plant_trace did not fail the role";
  EXPECT_EQ(node_->rejected_for("integrity error"), 1u);
  ASSERT_TRUE(chunks_->write(plant_chunk(config_, 0, kLast)));
  ASSERT_TRUE(rejected_reaches(2));
  EXPECT_EQ(node_->rejected_for("integrity error"), 2u) << "nothing more is measured";
  expect_nothing_measured();
}

}  // namespace
}  // namespace mrlc
