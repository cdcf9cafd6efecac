// Loading, layering and validating YAML configurations (mrlc/config_loader.h).
#include "mrlc/config_loader.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "mrlc/analysis.h"
#include "mrlc/experiment.h"

namespace mrlc {
namespace {

namespace fs = std::filesystem;

const std::string kDefaultFile = std::string(MRLC_SOURCE_DIR) + "/config/seiko_tt3000.yaml";

/// Field-by-field equality of two configurations (doubles compared exactly).
void ExpectSameConfig(const Config& a, const Config& b) {
  EXPECT_EQ(a.robot, b.robot);

  EXPECT_EQ(a.task.sample_rate_Hz, b.task.sample_rate_Hz);
  EXPECT_EQ(a.task.control_period_samples, b.task.control_period_samples);
  EXPECT_EQ(a.task.steps, b.task.steps);
  EXPECT_EQ(a.task.z1_start_m, b.task.z1_start_m);
  EXPECT_EQ(a.task.z1_depth_m, b.task.z1_depth_m);
  EXPECT_EQ(a.task.z1_segment_samples, b.task.z1_segment_samples);
  EXPECT_EQ(a.task.theta_start, b.task.theta_start);
  EXPECT_EQ(a.task.theta_travel, b.task.theta_travel);
  EXPECT_EQ(a.task.theta_segment_samples, b.task.theta_segment_samples);

  EXPECT_EQ(a.reference_model.mass_Mm, b.reference_model.mass_Mm);
  EXPECT_EQ(a.reference_model.damping_Cm, b.reference_model.damping_Cm);
  EXPECT_EQ(a.reference_model.stiffness_Km, b.reference_model.stiffness_Km);
  EXPECT_EQ(a.reference_model.discretisation, b.reference_model.discretisation);

  EXPECT_EQ(a.plant.link_mass_kg, b.plant.link_mass_kg);
  EXPECT_EQ(a.plant.link2_length_m, b.plant.link2_length_m);
  EXPECT_EQ(a.plant.link3_length_m, b.plant.link3_length_m);
  EXPECT_EQ(a.plant.rotor_inertia, b.plant.rotor_inertia);
  EXPECT_EQ(a.plant.viscous_friction, b.plant.viscous_friction);
  EXPECT_EQ(a.plant.gravity_mps2, b.plant.gravity_mps2);
  EXPECT_EQ(a.plant.counterbalance_N, b.plant.counterbalance_N);
  EXPECT_EQ(a.plant.drive_gain, b.plant.drive_gain);
  EXPECT_EQ(a.plant.effort_limit, b.plant.effort_limit);
  EXPECT_EQ(a.plant.joint_lower, b.plant.joint_lower);
  EXPECT_EQ(a.plant.joint_upper, b.plant.joint_upper);
  EXPECT_EQ(a.plant.limit_stiffness, b.plant.limit_stiffness);
  EXPECT_EQ(a.plant.limit_damping, b.plant.limit_damping);
  EXPECT_EQ(a.plant.substeps, b.plant.substeps);

  EXPECT_EQ(a.surface.enabled, b.surface.enabled);
  EXPECT_EQ(a.surface.height_m, b.surface.height_m);
  EXPECT_EQ(a.surface.height_variation_m, b.surface.height_variation_m);
  EXPECT_EQ(a.surface.stiffness, b.surface.stiffness);
  EXPECT_EQ(a.surface.exponent, b.surface.exponent);
  EXPECT_EQ(a.surface.damping, b.surface.damping);

  EXPECT_EQ(a.servo.kp, b.servo.kp);
  EXPECT_EQ(a.servo.kv, b.servo.kv);

  EXPECT_EQ(a.learning.gain, b.learning.gain);
  EXPECT_EQ(a.learning.L1, b.learning.L1);
  EXPECT_EQ(a.learning.L2, b.learning.L2);
  EXPECT_EQ(a.learning.rho, b.learning.rho);
  EXPECT_EQ(a.learning.forgetting_factor_psi, b.learning.forgetting_factor_psi);
  EXPECT_EQ(a.learning.bias_m0, b.learning.bias_m0);

  EXPECT_EQ(a.measurement.encoder_quantisation, b.measurement.encoder_quantisation);
  EXPECT_EQ(a.measurement.joint1_m_per_pulse, b.measurement.joint1_m_per_pulse);
  EXPECT_EQ(a.measurement.pulses_per_rev, b.measurement.pulses_per_rev);
  EXPECT_EQ(a.measurement.quadrature, b.measurement.quadrature);
  EXPECT_EQ(a.measurement.gear_ratio, b.measurement.gear_ratio);
  EXPECT_EQ(a.measurement.velocity, b.measurement.velocity);

  ASSERT_EQ(a.force_noise.size(), b.force_noise.size());
  for (std::size_t i = 0; i < a.force_noise.size(); ++i) {
    SCOPED_TRACE("force_noise[" + std::to_string(i) + "]");
    const ForceNoiseStage& x = a.force_noise[i];
    const ForceNoiseStage& y = b.force_noise[i];
    EXPECT_EQ(x.model, y.model);
    EXPECT_EQ(x.bound_N, y.bound_N);
    EXPECT_EQ(x.sigma_N, y.sigma_N);
    EXPECT_EQ(x.step_N, y.step_N);
    EXPECT_EQ(x.bias_N, y.bias_N);
    EXPECT_EQ(x.drift_N_per_sqrt_s, y.drift_N_per_sqrt_s);
    EXPECT_EQ(x.probability, y.probability);
    EXPECT_EQ(x.magnitude_N, y.magnitude_N);
  }

  EXPECT_EQ(a.disturbance.fluctuation_bound, b.disturbance.fluctuation_bound);
  EXPECT_EQ(a.disturbance.initial_position_error, b.disturbance.initial_position_error);
  EXPECT_EQ(a.disturbance.initial_velocity_error, b.disturbance.initial_velocity_error);

  EXPECT_EQ(a.analysis.horizon_trials, b.analysis.horizon_trials);
  EXPECT_EQ(a.analysis.growth_limit, b.analysis.growth_limit);
  EXPECT_EQ(a.analysis.lifted_each_trial, b.analysis.lifted_each_trial);

  EXPECT_EQ(a.learning.law, b.learning.law);
  EXPECT_EQ(a.timing.mode, b.timing.mode);
  EXPECT_EQ(a.timing.realtime_rate_Hz, b.timing.realtime_rate_Hz);
  EXPECT_EQ(a.timing.realtime_priority, b.timing.realtime_priority);
  EXPECT_EQ(a.timing.keep_cpus_awake, b.timing.keep_cpus_awake);

  EXPECT_EQ(a.experiment.trials, b.experiment.trials);
  EXPECT_EQ(a.experiment.seed, b.experiment.seed);

  EXPECT_EQ(a.recording.mcap, b.recording.mcap);
  EXPECT_EQ(a.recording.mcap_compression, b.recording.mcap_compression);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// text without the one line that starts with prefix (fails the test if there is not exactly one).
std::string WithoutLine(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string out, line;
  int removed = 0;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) {
      ++removed;
      continue;
    }
    out += line + "\n";
  }
  EXPECT_EQ(removed, 1) << "lines starting with \"" << prefix << "\"";
  return out;
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// Each test gets a fresh directory for its YAML files, removed afterwards.
class ConfigLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "mrlc_config_test_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  /// Writes text to name inside the test directory and returns its path.
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  /// Loads and expects a ConfigError; returns it for inspection.
  static ConfigError Refused(const std::vector<std::string>& files, const std::vector<std::string>& overrides = {}) {
    try {
      load_config(files, overrides);
    } catch (const ConfigError& e) {
      return e;
    }
    ADD_FAILURE() << "the configuration was accepted";
    return ConfigError("", "", "");
  }

  fs::path dir_;
};

TEST_F(ConfigLoaderTest, DefaultFileEqualsDefaultConfig) {
  const LoadedConfig loaded = load_config({kDefaultFile}, {});
  ExpectSameConfig(loaded.config, Config{});
  EXPECT_EQ(loaded.sources, std::vector<std::string>{kDefaultFile});
}

TEST_F(ConfigLoaderTest, LaterFileOverridesOneKeyAndKeepsTheOthers) {
  const std::string layer =
      Write("layer.yaml", "plant:\n  gravity_mps2: 0.0\nforce_noise:\n  - {model: gaussian, sigma_N: 0.25}\n");
  const LoadedConfig loaded = load_config({kDefaultFile, layer}, {});

  Config expected;
  expected.plant.gravity_mps2 = 0.0;
  ForceNoiseStage stage;
  stage.model = ForceNoiseStage::Model::kGaussian;
  stage.sigma_N = 0.25;
  expected.force_noise = {stage};
  ExpectSameConfig(loaded.config, expected);
  EXPECT_EQ(loaded.sources, (std::vector<std::string>{kDefaultFile, layer}));
}

TEST_F(ConfigLoaderTest, RealtimeOverlayChangesTheTimingOnly) {
  const std::string overlay = std::string(MRLC_SOURCE_DIR) + "/config/timing/realtime-1khz.yaml";
  Config expected;
  expected.timing.mode = TimingConfig::Mode::kRealtime;
  expected.timing.realtime_rate_Hz = 1000.0;
  expected.timing.realtime_priority = 50;
  expected.timing.keep_cpus_awake = true;
  ExpectSameConfig(load_config({kDefaultFile, overlay}, {}).config, expected);
}

TEST_F(ConfigLoaderTest, RecordingMcapCompressionIsZstdByDefaultAndOneOfThree) {
  using C = RecordingConfig::Compression;
  EXPECT_EQ(load_config({kDefaultFile}, {}).config.recording.mcap_compression, C::kZstd);
  EXPECT_EQ(load_config({kDefaultFile}, {"recording.mcap_compression=lz4"}).config.recording.mcap_compression, C::kLz4);
  EXPECT_EQ(load_config({kDefaultFile}, {"recording.mcap_compression=none"}).config.recording.mcap_compression,
            C::kNone);
  const ConfigError e = Refused({kDefaultFile}, {"recording.mcap_compression=gzip"});
  EXPECT_EQ(e.key_path(), "recording.mcap_compression");
  EXPECT_TRUE(Contains(e.reason(), "zstd")) << e.what();
}

TEST_F(ConfigLoaderTest, RecordingMcapIsOffByDefaultAndOnlyABoolean) {
  EXPECT_FALSE(load_config({kDefaultFile}, {}).config.recording.mcap);
  Config expected;
  expected.recording.mcap = true;
  ExpectSameConfig(load_config({kDefaultFile}, {"recording.mcap=true"}).config, expected);
  const std::string layer = Write("record.yaml", "recording:\n  mcap: true\n");
  EXPECT_TRUE(load_config({kDefaultFile, layer}, {}).config.recording.mcap);
  EXPECT_FALSE(load_config({kDefaultFile, layer}, {"recording.mcap=false"}).config.recording.mcap);
  for (const std::string value : {"1", "yes", "on", "'true'", "[true]"}) {
    SCOPED_TRACE(value);
    const ConfigError e = Refused({kDefaultFile}, {"recording.mcap=" + value});
    EXPECT_EQ(e.key_path(), "recording.mcap");
    EXPECT_TRUE(Contains(e.reason(), "expected true or false")) << e.what();
  }
  const ConfigError unknown = Refused({kDefaultFile}, {"recording.mcpa=true"});
  EXPECT_EQ(unknown.key_path(), "recording.mcpa");
  EXPECT_TRUE(Contains(unknown.reason(), "did you mean recording.mcap?")) << unknown.what();
  const std::string without =
      WithoutLine(WithoutLine(WithoutLine(ReadText(kDefaultFile), "recording:"), "  mcap:"), "  mcap_compression:");
  const ConfigError no_section = Refused({Write("base.yaml", without)});
  EXPECT_EQ(no_section.key_path(), "recording");
  EXPECT_TRUE(Contains(no_section.reason(), "missing key")) << no_section.what();
  const ConfigError missing = Refused({Write("empty.yaml", without + "recording: {}\n")});
  EXPECT_EQ(missing.key_path(), "recording.mcap");
  EXPECT_TRUE(Contains(missing.reason(), "missing key")) << missing.what();
}

TEST_F(ConfigLoaderTest, LaterSequenceReplacesTheEarlierOneWholesale) {
  const std::string two =
      Write("two.yaml", "force_noise:\n  - {model: uniform, bound_N: 1}\n  - {model: quantised, step_N: 0.5}\n");
  const std::string none = Write("none.yaml", "force_noise: []\n");
  EXPECT_EQ(load_config({kDefaultFile, two}, {}).config.force_noise.size(), 2u);
  EXPECT_TRUE(load_config({kDefaultFile, two, none}, {}).config.force_noise.empty());
}

TEST_F(ConfigLoaderTest, SetOverridesAScalarAndASequence) {
  const LoadedConfig loaded = load_config(
      {kDefaultFile}, {"learning.rho=0.25", "servo.kp=[1, 2, 3]", "measurement.velocity=backward_difference"});
  Config expected;
  expected.learning.rho = 0.25;
  expected.servo.kp = Vec3(1, 2, 3);
  expected.measurement.velocity = MeasurementConfig::Velocity::kBackwardDifference;
  ExpectSameConfig(loaded.config, expected);
  EXPECT_EQ(loaded.sources,
            (std::vector<std::string>{kDefaultFile, "--set learning.rho=0.25", "--set servo.kp=[1, 2, 3]",
                                      "--set measurement.velocity=backward_difference"}));
}

TEST_F(ConfigLoaderTest, SetAppliesAfterTheFilesInOrder) {
  const std::string layer = Write("layer.yaml", "experiment:\n  trials: 7\n");
  const LoadedConfig loaded = load_config({kDefaultFile, layer}, {"experiment.trials=8", "experiment.trials=9"});
  EXPECT_EQ(loaded.config.experiment.trials, 9);
}

TEST_F(ConfigLoaderTest, SetOfAnUnknownKeyIsRefused) {
  const ConfigError e = Refused({kDefaultFile}, {"plant.viscous_frictoin=[1, 1, 1]"});
  EXPECT_EQ(e.source(), "--set");
  EXPECT_EQ(e.key_path(), "plant.viscous_frictoin");
  EXPECT_TRUE(Contains(e.reason(), "unknown key")) << e.what();
  EXPECT_TRUE(Contains(e.reason(), "plant.viscous_friction")) << e.what();
}

TEST_F(ConfigLoaderTest, SetBelowALeafIsAnUnknownKey) {
  const ConfigError e = Refused({kDefaultFile}, {"plant.substeps.count=3"});
  EXPECT_EQ(e.source(), "--set");
  EXPECT_EQ(e.key_path(), "plant.substeps.count");
  EXPECT_TRUE(Contains(e.reason(), "unknown key")) << e.what();
}

TEST_F(ConfigLoaderTest, MalformedSetIsRefused) {
  for (const std::string text : {"learning.rho", "=0.5", "learning..rho=0.5", "learning.=0.5"}) {
    SCOPED_TRACE(text);
    const ConfigError e = Refused({kDefaultFile}, {text});
    EXPECT_EQ(e.source(), "--set");
    EXPECT_TRUE(Contains(e.what(), "malformed")) << e.what();
  }
}

TEST_F(ConfigLoaderTest, SetCanSupplyAKeyTheFilesLack) {
  const std::string base = Write("base.yaml", WithoutLine(ReadText(kDefaultFile), "  seed:"));
  EXPECT_EQ(load_config({base}, {"experiment.seed=5"}).config.experiment.seed, 5u);
}

TEST_F(ConfigLoaderTest, UnknownKeyInAFileNamesTheFileAndTheFullPath) {
  const std::string layer = Write("typo.yaml", "plant:\n  viscous_frictoin: [1, 1, 1]\n");
  const ConfigError e = Refused({kDefaultFile, layer});
  EXPECT_EQ(e.source(), layer);
  EXPECT_EQ(e.key_path(), "plant.viscous_frictoin");
  EXPECT_TRUE(Contains(e.what(), layer)) << e.what();
  EXPECT_TRUE(Contains(e.what(), "plant.viscous_frictoin")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "unknown key")) << e.what();
  EXPECT_TRUE(Contains(e.reason(), "did you mean plant.viscous_friction")) << e.what();
}

TEST_F(ConfigLoaderTest, UnknownTopLevelKeyIsRefused) {
  const std::string layer = Write("extra.yaml", "controller:\n  kp: 1\n");
  const ConfigError e = Refused({kDefaultFile, layer});
  EXPECT_EQ(e.source(), layer);
  EXPECT_EQ(e.key_path(), "controller");
  EXPECT_TRUE(Contains(e.reason(), "unknown key")) << e.what();
}

TEST_F(ConfigLoaderTest, MisspeltKeyIsReportedAsUnknownRatherThanAsMissing) {
  std::string text = ReadText(kDefaultFile);
  const std::string key = "  substeps:";
  text.replace(text.find(key), key.size(), "  substep:");
  const std::string file = Write("misspelt.yaml", text);
  const ConfigError e = Refused({file});
  EXPECT_EQ(e.key_path(), "plant.substep");
  EXPECT_TRUE(Contains(e.reason(), "did you mean plant.substeps")) << e.what();
}

TEST_F(ConfigLoaderTest, MissingKeyIsRefusedNamingTheFiles) {
  const std::string base = Write("base.yaml", WithoutLine(ReadText(kDefaultFile), "  substeps:"));
  const std::string layer = Write("layer.yaml", "task:\n  steps: 10\n");
  const ConfigError e = Refused({base, layer});
  EXPECT_EQ(e.source(), base + ", " + layer);
  EXPECT_EQ(e.key_path(), "plant.substeps");
  EXPECT_TRUE(Contains(e.reason(), "missing key")) << e.what();
  EXPECT_EQ(std::string(e.what()), base + ", " + layer + ": plant.substeps: " + e.reason());
}

TEST_F(ConfigLoaderTest, MissingSectionIsRefused) {
  const std::string text = ReadText(kDefaultFile);
  const std::string cut = text.substr(0, text.find("experiment:"));
  const std::string base = Write("base.yaml", cut);
  const ConfigError e = Refused({base});
  EXPECT_EQ(e.key_path(), "experiment");
  EXPECT_TRUE(Contains(e.reason(), "missing key")) << e.what();
}

TEST_F(ConfigLoaderTest, MissingForceNoiseParameterIsRefused) {
  const std::string layer = Write("noise.yaml", "force_noise:\n  - {model: bias_drift, bias_N: 0.1}\n");
  const ConfigError e = Refused({kDefaultFile, layer});
  EXPECT_EQ(e.key_path(), "force_noise[0].drift_N_per_sqrt_s");
  EXPECT_TRUE(Contains(e.reason(), "missing key")) << e.what();
}

TEST_F(ConfigLoaderTest, WrongTypeIsRefused) {
  struct Case {
    std::string yaml, key_path, reason;
  };
  const std::vector<Case> cases = {
      {"surface:\n  enabled: 3\n", "surface.enabled", "expected true or false, got 3"},
      {"task:\n  sample_rate_Hz: fast\n", "task.sample_rate_Hz", "expected a number, got fast"},
      {"task:\n  sample_rate_Hz: \"244\"\n", "task.sample_rate_Hz", "expected a number"},
      {"task:\n  sample_rate_Hz:\n", "task.sample_rate_Hz", "expected a number, got nothing"},
      {"plant: 5\n", "plant", "expected a map"},
      {"servo:\n  kp: {a: 1}\n", "servo.kp", "expected a sequence of 3 numbers, got a map"},
      {"servo:\n  kp: [1, x, 3]\n", "servo.kp", "entry 2: expected a number, got x"},
      {"learning:\n  gain: adaptive\n", "learning.gain", "expected one of constant, inertia_scaled; got adaptive"},
      {"force_noise: {model: uniform}\n", "force_noise", "expected a sequence"},
      {"robot: [a, b]\n", "robot", "expected a non-empty string"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.yaml);
    const std::string layer = Write("layer.yaml", c.yaml);
    const ConfigError e = Refused({kDefaultFile, layer});
    EXPECT_EQ(e.source(), layer);
    EXPECT_EQ(e.key_path(), c.key_path);
    EXPECT_TRUE(Contains(e.reason(), c.reason)) << e.what();
  }
}

TEST_F(ConfigLoaderTest, WrongSizeIsRefused) {
  const std::string layer = Write("layer.yaml", "servo:\n  kv: [1, 2]\n");
  const ConfigError e = Refused({kDefaultFile, layer});
  EXPECT_EQ(e.source(), layer);
  EXPECT_EQ(e.key_path(), "servo.kv");
  EXPECT_EQ(e.reason(), "expected a sequence of 3 numbers, got 2");

  const ConfigError four = Refused({kDefaultFile}, {"servo.kv=[1, 2, 3, 4]"});
  EXPECT_EQ(four.source(), "--set");
  EXPECT_EQ(four.reason(), "expected a sequence of 3 numbers, got 4");
}

TEST_F(ConfigLoaderTest, OutOfRangeIsRefusedWithTheValueAndTheRange) {
  const ConfigError e = Refused({kDefaultFile}, {"learning.forgetting_factor_psi=1.0"});
  EXPECT_EQ(e.source(), "--set");
  EXPECT_EQ(e.key_path(), "learning.forgetting_factor_psi");
  EXPECT_EQ(e.reason(), "must be in [0, 1) (got 1.0)");
  EXPECT_EQ(std::string(e.what()), "--set: learning.forgetting_factor_psi: must be in [0, 1) (got 1.0)");
}

TEST_F(ConfigLoaderTest, BoundariesOfRangesAreWhereDocumented) {
  // Accepted: the closed ends.
  EXPECT_NO_THROW(load_config({kDefaultFile}, {"learning.forgetting_factor_psi=0", "surface.exponent=3",
                                               "task.steps=8192", "measurement.pulses_per_rev=[0, 1, 1]",
                                               "force_noise=[{model: outlier, probability: 1, magnitude_N: 0}]"}));
  struct Case {
    std::string set, key_path, reason;
  };
  const std::vector<Case> cases = {
      {"learning.rho=0", "learning.rho", "must be in (0, 10) (got 0)"},
      {"learning.rho=10", "learning.rho", "must be in (0, 10) (got 10)"},
      {"surface.exponent=0.99", "surface.exponent", "must be in [1, 3] (got 0.99)"},
      {"task.sample_rate_Hz=0", "task.sample_rate_Hz", "must be in [1, 100000] (got 0)"},
      {"task.steps=1", "task.steps", "must be in [2, 8192] (got 1)"},
      {"task.steps=8193", "task.steps", "must be in [2, 8192] (got 8193)"},
      {"task.control_period_samples=0", "task.control_period_samples", "must be in [1, 1000] (got 0)"},
      {"plant.substeps=1001", "plant.substeps", "must be in [1, 1000] (got 1001)"},
      {"plant.link_mass_kg=[6, 0, 2]", "plant.link_mass_kg", "entry 2 must be in (0, 1000] (got 0)"},
      {"plant.viscous_friction=[1, 1, -1]", "plant.viscous_friction", "entry 3 must be in [0, 1e+06] (got -1)"},
      {"measurement.pulses_per_rev=[0, 0, 800]", "measurement.pulses_per_rev", "entry 2 must be in [1, 1e+07] (got 0)"},
      {"analysis.growth_limit=1", "analysis.growth_limit", "must be in (1, 1e+12] (got 1)"},
      {"experiment.trials=10001", "experiment.trials", "must be in [1, 10000] (got 10001)"},
      {"force_noise=[{model: outlier, probability: 1.5, magnitude_N: 1}]", "force_noise[0].probability",
       "must be in [0, 1] (got 1.5)"},
      {"plant.joint_upper=[0.1, 2.9, 0.3]", "plant.joint_upper", "entry 3 must be > joint_lower"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.set);
    const ConfigError e = Refused({kDefaultFile}, {c.set});
    EXPECT_EQ(e.source(), "--set");
    EXPECT_EQ(e.key_path(), c.key_path);
    EXPECT_TRUE(Contains(e.reason(), c.reason)) << e.what();
  }
}

TEST_F(ConfigLoaderTest, NonFiniteNumbersAreRefused) {
  for (const std::string value : {".nan", ".inf", "-.inf", "1e999"}) {
    SCOPED_TRACE(value);
    const ConfigError f = Refused({kDefaultFile}, {"surface.height_m=" + value});
    EXPECT_EQ(f.key_path(), "surface.height_m");
    EXPECT_TRUE(Contains(f.reason(), "finite")) << f.what();
    const ConfigError g = Refused({kDefaultFile}, {"servo.kp=[1, " + value + ", 1]"});
    EXPECT_EQ(g.key_path(), "servo.kp");
    EXPECT_TRUE(Contains(g.reason(), "finite")) << g.what();
  }
}

TEST_F(ConfigLoaderTest, IntegerGivenAsAFractionIsRefused) {
  const std::string layer = Write("layer.yaml", "task:\n  steps: 2.5\n");
  const ConfigError e = Refused({kDefaultFile, layer});
  EXPECT_EQ(e.source(), layer);
  EXPECT_EQ(e.key_path(), "task.steps");
  EXPECT_EQ(e.reason(), "expected an integer, got 2.5");
}

TEST_F(ConfigLoaderTest, SeedTakesTheWholeUnsigned64BitRange) {
  EXPECT_EQ(load_config({kDefaultFile}, {"experiment.seed=18446744073709551615"}).config.experiment.seed,
            std::numeric_limits<std::uint64_t>::max());
  for (const std::string value : {"18446744073709551616", "-1", "1.5"}) {
    SCOPED_TRACE(value);
    const ConfigError e = Refused({kDefaultFile}, {"experiment.seed=" + value});
    EXPECT_EQ(e.key_path(), "experiment.seed");
    EXPECT_TRUE(Contains(e.reason(), "unsigned 64-bit integer")) << e.what();
  }
}

TEST_F(ConfigLoaderTest, UnstableReferenceModelIsRefused) {
  // Euler (49) of M_m = 0.5, C_m = 200 at Delta = 5 / 244 s: 1 - Delta C_m / M_m = -7.2, far outside the unit circle.
  const std::string layer = Write("fast.yaml", "reference_model:\n  mass_Mm: [0.5, 40, 40]\n");
  const ConfigError e = Refused({kDefaultFile, layer});
  EXPECT_EQ(e.key_path(), "reference_model");
  EXPECT_EQ(e.source(), kDefaultFile + ", " + layer);  // the layer gave M_m, the default file C_m and K_m.
  EXPECT_TRUE(Contains(e.reason(), "not asymptotically stable")) << e.what();

  const ConfigError set = Refused(
      {kDefaultFile}, {"reference_model.mass_Mm=[0.5, 40, 40]", "reference_model.damping_Cm=[200, 200, 200]",
                       "reference_model.stiffness_Km=[800, 1000, 1000]", "reference_model.discretisation=euler"});
  EXPECT_EQ(set.key_path(), "reference_model");
  EXPECT_EQ(set.source(), "--set");

  // The same impedance, exactly discretised, is stable: the refusal was about stability, not range.
  EXPECT_NO_THROW(load_config({kDefaultFile, layer}, {"reference_model.discretisation=zoh"}));
}

TEST_F(ConfigLoaderTest, SyntaxErrorNamesTheLine) {
  const std::string bad =
      Write("bad.yaml", "plant:\n  gravity_mps2: 9.81\n  drive_gain: [1, 1, 1\nservo:\n  kp: [1, 2, 3]\n");
  const ConfigError e = Refused({kDefaultFile, bad});
  const std::string what = e.what();
  EXPECT_EQ(what.rfind(bad + ":", 0), 0u) << what;
  EXPECT_TRUE(Contains(what, "YAML syntax error")) << what;
  // The flow sequence opened on line 3 is found unclosed on line 4.
  EXPECT_TRUE(Contains(what, bad + ":4:")) << what;

  const std::string indent = Write("indent.yaml", "task:\n  steps: 5\n    extra: 1\n");
  EXPECT_TRUE(Contains(Refused({indent}).what(), indent + ":3:")) << Refused({indent}).what();
}

TEST_F(ConfigLoaderTest, MissingFileIsRefused) {
  const std::string absent = (dir_ / "absent.yaml").string();
  const ConfigError e = Refused({kDefaultFile, absent});
  EXPECT_EQ(e.source(), absent);
  EXPECT_TRUE(Contains(e.what(), absent)) << e.what();
}

TEST_F(ConfigLoaderTest, DuplicateKeyIsRefused) {
  const std::string layer = Write("dup.yaml", "task:\n  steps: 10\n  steps: 20\n");
  const ConfigError e = Refused({kDefaultFile, layer});
  EXPECT_EQ(e.source(), layer);
  EXPECT_EQ(e.key_path(), "task.steps");
  EXPECT_TRUE(Contains(e.reason(), "duplicate")) << e.what();
}

TEST_F(ConfigLoaderTest, ForceNoiseStagesTakeExactlyTheKeysOfTheirModel) {
  const std::string all = Write("all.yaml",
                                "force_noise:\n"
                                "  - {model: uniform, bound_N: 0.5}\n"
                                "  - {model: gaussian, sigma_N: 0.1}\n"
                                "  - {model: quantised, step_N: 0.05}\n"
                                "  - {model: bias_drift, bias_N: 0.2, drift_N_per_sqrt_s: 0.01}\n"
                                "  - {model: outlier, probability: 0.001, magnitude_N: 20}\n");
  const std::vector<ForceNoiseStage> stages = load_config({kDefaultFile, all}, {}).config.force_noise;
  ASSERT_EQ(stages.size(), 5u);
  using M = ForceNoiseStage::Model;
  EXPECT_EQ(stages[0].model, M::kUniform);
  EXPECT_EQ(stages[0].bound_N, 0.5);
  EXPECT_EQ(stages[1].model, M::kGaussian);
  EXPECT_EQ(stages[1].sigma_N, 0.1);
  EXPECT_EQ(stages[2].model, M::kQuantised);
  EXPECT_EQ(stages[2].step_N, 0.05);
  EXPECT_EQ(stages[3].model, M::kBiasDrift);
  EXPECT_EQ(stages[3].bias_N, 0.2);
  EXPECT_EQ(stages[3].drift_N_per_sqrt_s, 0.01);
  EXPECT_EQ(stages[4].model, M::kOutlier);
  EXPECT_EQ(stages[4].probability, 0.001);
  EXPECT_EQ(stages[4].magnitude_N, 20.0);

  const std::string wrong =
      Write("wrong.yaml", "force_noise:\n  - {model: gaussian, sigma_N: 0.1}\n  - {model: uniform, sigma_N: 0.1}\n");
  const ConfigError e = Refused({kDefaultFile, wrong});
  EXPECT_EQ(e.source(), wrong);
  EXPECT_EQ(e.key_path(), "force_noise[1].sigma_N");
  EXPECT_TRUE(Contains(e.reason(), "unknown key")) << e.what();

  const ConfigError model = Refused({kDefaultFile}, {"force_noise=[{model: pink, sigma_N: 1}]"});
  EXPECT_EQ(model.key_path(), "force_noise[0].model");
  EXPECT_EQ(model.source(), "--set");
}

TEST_F(ConfigLoaderTest, EffectiveYamlLoadsBackToTheSameConfig) {
  const std::string layer = Write("layer.yaml",
                                  "robot: 'seiko_tt3000 #2'\n"
                                  "plant:\n  link2_length_m: 0.1234567890123456789\n  gravity_mps2: 9.80665\n"
                                  "surface:\n  stiffness: 3.3e+4\n  height_m: -1e-7\n"
                                  "force_noise:\n  - {model: gaussian, sigma_N: 0.1}\n  - {model: outlier, "
                                  "probability: 0.3, magnitude_N: 1.0e1}\n");
  const LoadedConfig first =
      load_config({kDefaultFile, layer}, {"learning.L2=[0.1, 0.2, 0.30000000000000004]",
                                          "experiment.seed=12345678901234567890", "learning.gain=inertia_scaled"});
  EXPECT_EQ(first.config.robot, "seiko_tt3000 #2");
  EXPECT_EQ(first.config.learning.L2[2], 0.30000000000000004);
  EXPECT_NE(first.config.learning.L2[2], 0.3);

  const std::string effective = Write("effective.yaml", first.effective_yaml);
  const LoadedConfig second = load_config({effective}, {});
  ExpectSameConfig(second.config, first.config);
  EXPECT_EQ(second.effective_yaml, first.effective_yaml);
  EXPECT_EQ(second.sources, std::vector<std::string>{effective});

  // All keys are present: removing any line of a top-level key breaks it.
  EXPECT_TRUE(Contains(first.effective_yaml, "seed: 12345678901234567890")) << first.effective_yaml;
  EXPECT_TRUE(Contains(first.effective_yaml, "lifted_each_trial: false")) << first.effective_yaml;
}

TEST_F(ConfigLoaderTest, EffectiveYamlOfTheDefaultFileLoadsBackToTheDefaults) {
  const LoadedConfig first = load_config({kDefaultFile}, {});
  const std::string effective = Write("effective.yaml", first.effective_yaml);
  ExpectSameConfig(load_config({effective}, {}).config, Config{});
}

TEST_F(ConfigLoaderTest, ErrorTextJoinsSourceKeyPathAndReason) {
  const ConfigError with_key("a.yaml", "plant.substeps", "must be >= 1 (got 0)");
  EXPECT_EQ(std::string(with_key.what()), "a.yaml: plant.substeps: must be >= 1 (got 0)");
  EXPECT_EQ(with_key.source(), "a.yaml");
  EXPECT_EQ(with_key.key_path(), "plant.substeps");
  EXPECT_EQ(with_key.reason(), "must be >= 1 (got 0)");
  const ConfigError without_key("a.yaml:3:4", "", "YAML syntax error: x");
  EXPECT_EQ(std::string(without_key.what()), "a.yaml:3:4: YAML syntax error: x");
}

// ---------------------------------------------------------------------------------------------------------
// Issue 11: what configuration fuzzing found.

TEST_F(ConfigLoaderTest, AnAliasIsRefusedNamingTheFileAndTheLine) {
  // Accepted before: counterbalance_N took the 9.81 of the anchor.
  const std::string layer = Write("alias.yaml", "plant:\n  gravity_mps2: &g 9.81\n  counterbalance_N: *g\n");
  const ConfigError e = Refused({kDefaultFile, layer});
  EXPECT_EQ(e.source(), layer + ":2:17") << e.what();
  EXPECT_TRUE(Contains(e.reason(), "aliases are not allowed")) << e.what();

  const ConfigError set = Refused({kDefaultFile}, {"servo.kp=[&k 1, *k, *k]"});
  EXPECT_EQ(set.source(), "--set");
  EXPECT_EQ(set.key_path(), "servo.kp");
  EXPECT_TRUE(Contains(set.reason(), "aliases are not allowed")) << set.what();
}

TEST_F(ConfigLoaderTest, AnAliasBombIsRefusedBeforeItGrows) {
  // "Billion laughs": nine levels of nine aliases each, 9^9 = 387 million strings once expanded.
  std::string text = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (char level = 'b'; level <= 'i'; ++level) {
    const char previous = static_cast<char>(level - 1);
    text += std::string(1, level) + ": &" + level + " [";
    for (int i = 0; i < 9; ++i) text += std::string(i == 0 ? "" : ", ") + "*" + previous;
    text += "]\n";
  }
  const std::string bomb = Write("bomb.yaml", text);
  const auto start = std::chrono::steady_clock::now();
  for (const std::vector<std::string>& files :
       {std::vector<std::string>{bomb}, std::vector<std::string>{kDefaultFile, bomb}}) {
    const ConfigError e = Refused(files);
    EXPECT_EQ(e.source(), bomb + ":1:4") << e.what();
    EXPECT_TRUE(Contains(e.reason(), "aliases are not allowed")) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
}

TEST_F(ConfigLoaderTest, DocumentsBeyondTheBoundsAreRefusedBeforeTheTreeIsBuilt) {
  const ConfigError deep = Refused(
      {kDefaultFile, Write("deep.yaml", "task: " + std::string(100000, '[') + std::string(100000, ']') + "\n")});
  EXPECT_TRUE(Contains(deep.reason(), "nested more than 32 deep")) << deep.what();
  EXPECT_TRUE(Contains(deep.source(), "deep.yaml:1:")) << deep.what();

  std::string many = "force_noise: [";
  for (int i = 0; i < 20000; ++i) many += "0, ";
  const ConfigError nodes = Refused({kDefaultFile, Write("many.yaml", many + "0]\n")});
  EXPECT_TRUE(Contains(nodes.reason(), "more than 10000 YAML nodes")) << nodes.what();

  const std::string big = Write("big.yaml", "# " + std::string((1 << 20) + 10, 'x') + "\n");
  const ConfigError size = Refused({kDefaultFile, big});
  EXPECT_EQ(size.source(), big);
  EXPECT_TRUE(Contains(size.reason(), "larger than 1024 KiB")) << size.what();

  // Only so many force-noise stages.
  std::string stages = "force_noise=[";
  for (int i = 0; i < 17; ++i) stages += std::string(i == 0 ? "" : ", ") + "{model: gaussian, sigma_N: 0.1}";
  const ConfigError chain = Refused({kDefaultFile}, {stages + "]"});
  EXPECT_EQ(chain.key_path(), "force_noise");
  EXPECT_TRUE(Contains(chain.reason(), "at most 16 stages (got 17)")) << chain.what();
}

TEST_F(ConfigLoaderTest, EveryNumberHasABoundedRange) {
  struct Case {
    std::string set, key_path, reason;
  };
  const std::vector<Case> cases = {
      {"task.sample_rate_Hz=100001", "task.sample_rate_Hz", "must be in [1, 100000]"},
      {"task.control_period_samples=1001", "task.control_period_samples", "must be in [1, 1000]"},
      {"task.steps=9000", "task.steps", "must be in [2, 8192]"},
      {"task.steps=99999999999999999999", "task.steps", "must be in [2, 8192] (got 99999999999999999999)"},
      {"task.z1_start_m=11", "task.z1_start_m", "must be in [-10, 10]"},
      {"task.z1_depth_m=21", "task.z1_depth_m", "must be in [-20, 20]"},
      {"task.z1_segment_samples=10000001", "task.z1_segment_samples", "must be in [1, 10000000]"},
      {"task.theta_start=[0, 7, 1.885]", "task.theta_start", "entry 2 must be in [-6.28319, 6.28319]"},
      {"task.theta_start=[1e300, 2.017, 1.885]", "task.theta_start", "entry 1 must be in [-10, 10]"},
      {"task.theta_travel=[0, 13, 0]", "task.theta_travel", "entry 2 must be in [-12.5664, 12.5664]"},
      {"task.theta_segment_samples=2147483647", "task.theta_segment_samples", "must be in [1, 10000000]"},
      {"reference_model.mass_Mm=[1e7, 40, 40]", "reference_model.mass_Mm", "entry 1 must be in [0.001, 1e+06]"},
      {"reference_model.damping_Cm=[200, 200, 1e9]", "reference_model.damping_Cm", "entry 3 must be in [0, 1e+08]"},
      {"reference_model.stiffness_Km=[1e11, 1000, 1000]", "reference_model.stiffness_Km",
       "entry 1 must be in [0, 1e+10]"},
      {"plant.link_mass_kg=[1e300, 4, 2]", "plant.link_mass_kg", "entry 1 must be in (0, 1000]"},
      {"plant.link2_length_m=1e300", "plant.link2_length_m", "must be in (0, 10]"},
      {"plant.link3_length_m=0", "plant.link3_length_m", "must be in (0, 10]"},
      {"plant.rotor_inertia=[3, 0.4, 1e5]", "plant.rotor_inertia", "entry 3 must be in (0, 10000]"},
      {"plant.viscous_friction=[1e7, 2, 1]", "plant.viscous_friction", "entry 1 must be in [0, 1e+06]"},
      {"plant.gravity_mps2=101", "plant.gravity_mps2", "must be in [0, 100]"},
      {"plant.counterbalance_N=2e6", "plant.counterbalance_N", "must be in [0, 1e+06]"},
      {"plant.drive_gain=[1, 1e-7, 1]", "plant.drive_gain", "entry 2 must be in [1e-06, 1e+06]"},
      {"plant.effort_limit=[1e8, 80, 40]", "plant.effort_limit", "entry 1 must be in (0, 1e+07]"},
      {"plant.joint_lower=[-11, 0, 0.3]", "plant.joint_lower", "entry 1 must be in [-10, 10]"},
      {"plant.joint_upper=[0.1, 7, 2.6]", "plant.joint_upper", "entry 2 must be in [-6.28319, 6.28319]"},
      {"plant.limit_stiffness=[1e11, 1e4, 1e4]", "plant.limit_stiffness", "entry 1 must be in [0, 1e+10]"},
      {"plant.limit_damping=[1e9, 50, 50]", "plant.limit_damping", "entry 1 must be in [0, 1e+08]"},
      {"plant.substeps=10000", "plant.substeps", "must be in [1, 1000]"},
      {"surface.height_m=-11", "surface.height_m", "must be in [-10, 10]"},
      {"surface.height_variation_m=2", "surface.height_variation_m", "must be in [0, 1]"},
      {"surface.stiffness=1e11", "surface.stiffness", "must be in [0, 1e+10]"},
      {"surface.damping=1e11", "surface.damping", "must be in [0, 1e+10]"},
      {"servo.kp=[1e7, 30, 7]", "servo.kp", "entry 1 must be in [0, 1e+06]"},
      {"servo.kv=[60, 6, 1e7]", "servo.kv", "entry 3 must be in [0, 1e+06]"},
      {"learning.L1=[1e7, 0, 0]", "learning.L1", "entry 1 must be in [0, 1e+06]"},
      {"learning.L2=[366, -1, 6.8]", "learning.L2", "entry 2 must be in [0, 1e+06]"},
      {"learning.bias_m0=[0, -2e6, 0]", "learning.bias_m0", "entry 2 must be in [-1e+06, 1e+06]"},
      {"measurement.joint1_m_per_pulse=1e-10", "measurement.joint1_m_per_pulse", "must be in [1e-09, 0.01]"},
      {"measurement.pulses_per_rev=[0, 1e8, 800]", "measurement.pulses_per_rev", "entry 2 must be in [1, 1e+07]"},
      {"measurement.quadrature=2048", "measurement.quadrature", "must be in [1, 1024]"},
      {"measurement.gear_ratio=[1, 50, 1e5]", "measurement.gear_ratio", "entry 3 must be in [0.001, 10000]"},
      {"force_noise=[{model: uniform, bound_N: 1e5}]", "force_noise[0].bound_N", "must be in [0, 10000]"},
      {"force_noise=[{model: gaussian, sigma_N: 1e5}]", "force_noise[0].sigma_N", "must be in [0, 10000]"},
      {"force_noise=[{model: quantised, step_N: 1e5}]", "force_noise[0].step_N", "must be in [0, 10000]"},
      {"force_noise=[{model: bias_drift, bias_N: -2e4, drift_N_per_sqrt_s: 0}]", "force_noise[0].bias_N",
       "must be in [-10000, 10000]"},
      {"force_noise=[{model: bias_drift, bias_N: 0, drift_N_per_sqrt_s: 1e5}]", "force_noise[0].drift_N_per_sqrt_s",
       "must be in [0, 10000]"},
      {"force_noise=[{model: outlier, probability: 0.1, magnitude_N: 1e6}]", "force_noise[0].magnitude_N",
       "must be in [0, 100000]"},
      {"disturbance.fluctuation_bound=[1e5, 0, 0]", "disturbance.fluctuation_bound", "entry 1 must be in [0, 10000]"},
      {"disturbance.initial_position_error=[0, 2, 0]", "disturbance.initial_position_error",
       "entry 2 must be in [0, 1]"},
      {"disturbance.initial_velocity_error=[0, 0, 11]", "disturbance.initial_velocity_error",
       "entry 3 must be in [0, 10]"},
      {"analysis.horizon_trials=2147483647", "analysis.horizon_trials", "must be in [1, 1000]"},
      {"analysis.growth_limit=1e13", "analysis.growth_limit", "must be in (1, 1e+12]"},
      {"timing.realtime_rate_Hz=1e6", "timing.realtime_rate_Hz", "must be in [0.1, 100000]"},
      {"timing.realtime_priority=100", "timing.realtime_priority", "must be in [0, 99]"},
      {"experiment.trials=2147483648", "experiment.trials", "must be in [1, 10000]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.set);
    const ConfigError e = Refused({kDefaultFile}, {c.set});
    EXPECT_EQ(e.source(), "--set");
    EXPECT_EQ(e.key_path(), c.key_path);
    EXPECT_TRUE(Contains(e.reason(), c.reason)) << e.what();
  }
}

TEST_F(ConfigLoaderTest, TheUpperBoundsThemselvesAreAccepted) {
  EXPECT_EQ(load_config({kDefaultFile}, {"task.steps=8192"}).config.task.steps, 8192);
  const LoadedConfig loaded =
      load_config({kDefaultFile}, {"plant.substeps=1000", "analysis.horizon_trials=1000", "experiment.trials=10000"});
  EXPECT_EQ(loaded.config.plant.substeps, 1000);
  EXPECT_EQ(loaded.config.analysis.horizon_trials, 1000);
  EXPECT_EQ(loaded.config.experiment.trials, 10000);
}

TEST_F(ConfigLoaderTest, EveryShippedAndStudiedConfigurationIsAccepted) {
  const std::string config_dir = std::string(MRLC_SOURCE_DIR) + "/config/";
  for (const std::string overlay :
       {"scenarios/ideal.yaml", "scenarios/paper.yaml", "scenarios/stiff-surface.yaml", "baselines/pd-only.yaml",
        "baselines/trajectory-ilc.yaml", "timing/realtime-1khz.yaml"}) {
    SCOPED_TRACE(overlay);
    EXPECT_NO_THROW(load_config({kDefaultFile, config_dir + overlay}, {}));
  }
  // deploy/study's sweeps, and the values the tests set.
  const std::vector<std::vector<std::string>> sets = {
      {"learning.gain=inertia_scaled", "learning.rho=0.25"},
      {"learning.gain=inertia_scaled", "learning.rho=2.25"},
      {"force_noise=[{model: uniform, bound_N: 0.4}]", "learning.forgetting_factor_psi=0.1"},
      {"disturbance.fluctuation_bound=[0.8, 0.04, 0.04]", "disturbance.initial_position_error=[4e-4, 2e-3, 2e-3]"},
      {"surface.stiffness=1e7"},
      {"timing.mode=realtime", "timing.realtime_rate_Hz=20000"},
  };
  for (const auto& set : sets) {
    SCOPED_TRACE(set.front());
    EXPECT_NO_THROW(load_config({kDefaultFile, config_dir + "scenarios/ideal.yaml"}, set));
  }
}

TEST_F(ConfigLoaderTest, AStartPoseOutsideTheJointLimitsIsRefused) {
  struct Case {
    std::vector<std::string> set;
    std::string key_path, reason;
  };
  const std::vector<Case> cases = {
      {{"task.z1_start_m=0.2"},
       "task.z1_start_m",
       "the start pose must lie within the joint limits: z1 = 0.2 is outside the joint limits [-0.2, 0.1]"},
      {{"task.theta_start=[0, 3.0, 1.885]"},
       "task.theta_start",
       "entry 2: the start pose must lie within the joint limits: 3 is outside"},
      {{"task.theta_start=[0, 2.017, 0.2]"},
       "task.theta_start",
       "entry 3: the start pose must lie within the joint limits: 0.2 is outside"},
      // The limits moved, not the start: the start is still what is named.
      {{"plant.joint_upper=[0.1, 2.0, 2.6]"},
       "task.theta_start",
       "entry 2: the start pose must lie within the joint limits"},
      // The starts the re-initialisation error may draw, and the far ends of the reference.
      {{"disturbance.initial_position_error=[0.15, 0, 0]"},
       "disturbance.initial_position_error",
       "entry 1: the start pose +- this"},
      {{"task.z1_depth_m=0.3"}, "task.z1_depth_m", "the reference reaches z1_start_m - z1_depth_m = -0.3"},
      {{"task.theta_travel=[0, 1, 0]"},
       "task.theta_travel",
       "entry 2: the reference reaches theta_start + theta_travel = 3.017"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.set.front());
    const ConfigError e = Refused({kDefaultFile}, c.set);
    EXPECT_EQ(e.key_path(), c.key_path) << e.what();
    EXPECT_TRUE(Contains(e.reason(), c.reason)) << e.what();
  }
  // The source is the file that gave the start pose.
  const ConfigError from_file = Refused({kDefaultFile}, {"plant.joint_upper=[0.1, 2.0, 2.6]"});
  EXPECT_EQ(from_file.source(), kDefaultFile);
  // On the limits is within them.
  EXPECT_NO_THROW(load_config({kDefaultFile}, {"task.theta_start=[0, 2.3, 1.885]", "task.theta_travel=[0, 0.6, -0.5]",
                                               "task.z1_start_m=0.1", "task.z1_depth_m=0.3"}));
}

TEST_F(ConfigLoaderTest, FrictionTheExplicitIntegrationCannotFollowIsRefused) {
  // Joint 3: M_33 = m3 a3^2 + rotor = 0.28 kg m^2; h = (5 / 244 s) / 20 substeps: h b / M = 36.6 > 2.785.
  const ConfigError e = Refused({kDefaultFile}, {"plant.viscous_friction=[1e4, 1e4, 1e4]"});
  EXPECT_EQ(e.key_path(), "plant.viscous_friction");
  EXPECT_TRUE(Contains(e.reason(), "entry 2 is too large for the explicit integration")) << e.what();
  EXPECT_TRUE(Contains(e.reason(), "RK4 diverges")) << e.what();

  // b3 = 700: 2.56, inside; 1000: 3.66, outside until the step is short enough (27 substeps: 2.71).
  EXPECT_NO_THROW(load_config({kDefaultFile}, {"plant.viscous_friction=[20, 2, 700]"}));
  const ConfigError b3 =
      Refused({kDefaultFile}, {"plant.viscous_friction=[20, 2, 1000]", "plant.limit_damping=[1e3, 50, 0]"});
  EXPECT_EQ(b3.key_path(), "plant.viscous_friction");
  EXPECT_TRUE(Contains(b3.reason(), "entry 3 is too large")) << b3.what();
  EXPECT_TRUE(Contains(b3.reason(), "raise plant.substeps to 27")) << b3.what();
  EXPECT_NO_THROW(load_config({kDefaultFile}, {"plant.viscous_friction=[20, 2, 1000]",
                                               "plant.limit_damping=[1e3, 50, 0]", "plant.substeps=27"}));

  // The end stops: their damping adds to the friction inside; their spring is bounded the same way.
  const ConfigError damping = Refused({kDefaultFile}, {"plant.limit_damping=[1e3, 50, 1000]"});
  EXPECT_EQ(damping.key_path(), "plant.limit_damping");
  const ConfigError spring = Refused({kDefaultFile}, {"plant.limit_stiffness=[1e6, 1e4, 1e9]"});
  EXPECT_EQ(spring.key_path(), "plant.limit_stiffness");
  EXPECT_TRUE(Contains(spring.reason(), "entry 3 is too large")) << spring.what();
}

// --check (analysis.h) meets a configuration the loader cannot see through: a plant whose integration
// diverges. Built in code, past the loader.
TEST(CheckBeforeTrials, ADivergingSimulationIsReportedAsNumericallyUnstable) {
  Config config;
  config.plant.viscous_friction = Vec3(1e4, 1e4, 1e4);
  const ConvergenceAnalysis analysis = check_before_trials(config);
  EXPECT_FALSE(analysis.converges);
  EXPECT_EQ(analysis.verdict.rfind("numerically unstable: ", 0), 0u) << analysis.verdict;
  EXPECT_TRUE(Contains(analysis.verdict, "not finite from step")) << analysis.verdict;
  EXPECT_TRUE(std::isnan(analysis.p_bar));
  EXPECT_FALSE(Contains(analysis.verdict, "convergence predicted")) << analysis.verdict;
}

TEST(CheckBeforeTrials, ANonFiniteValueAnywhereInTheTrialIsNamedWithItsStep) {
  const Config config;
  Experiment experiment(nominal(config));
  TrialRecord record;
  experiment.run_trial(0, experiment.learning_law().initial_profile(), record);
  ASSERT_TRUE(analyse_convergence(experiment, record, config.analysis).converges);  // the default, intact

  TrialRecord state = record;
  state.true_state[100][4] = std::numeric_limits<double>::quiet_NaN();
  const ConvergenceAnalysis a = analyse_convergence(experiment, state, config.analysis);
  EXPECT_FALSE(a.converges);
  EXPECT_TRUE(Contains(a.verdict, "the simulated state x(j) of the analysed trial is not finite from step 100 of 720"))
      << a.verdict;

  TrialRecord error = record;
  error.impedance_error[300][5] = std::numeric_limits<double>::infinity();
  const ConvergenceAnalysis b = analyse_convergence(experiment, error, config.analysis);
  EXPECT_FALSE(b.converges);
  EXPECT_TRUE(Contains(b.verdict, "impedance error w_hat(j) of the analysed trial is not finite from step 300"))
      << b.verdict;
}

}  // namespace
}  // namespace mrlc
