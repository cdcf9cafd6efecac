// A recorded run's readings (components/force_sensor/recorded_readings.h): MCAP files made here with the
// project's writer and the generated type support, as the logger writes run.mcap (one omgidl schema per
// type, one cdr channel per topic, every sample as serialized). The lookup gives back what was written, bit
// for bit; each defect of the file is refused with its message, every one starting from a file that loads.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <mrlc_idl/mrlcPubSubTypes.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mrlc/dds/trace.h"
#include "mrlc/mcap/writer.h"
#include "recorded_readings.h"

namespace mrlc::force_replay {
namespace {

constexpr int kSteps = 200;  // N: a trial's 201 states in two chunks, 128 + 73 steps
constexpr int kTrials = 3;

/// The measured force recorded at (k, j): different at every step and joint, no short decimal.
Vec3 recorded_force(int k, int j) { return Vec3(k + j / 3.0, -0.1 * j - k / 7.0, 1e-3 * (1000 * k + j) + 1.0 / 9); }
/// The true force recorded at (k, j).
Vec3 recorded_true_force(int k, int j) { return Vec3(std::sqrt(1.0 + k + j), 0.0, -j / 11.0); }

template <class PubSubT>
std::vector<std::uint8_t> serialized(const typename PubSubT::type& sample) {
  PubSubT type;
  auto* data = const_cast<typename PubSubT::type*>(&sample);  // serialize() only reads it
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(data)());
  EXPECT_TRUE(type.serialize(data, &payload));
  return {payload.data, payload.data + payload.length};
}

msg::ForceTrace force_chunk(int k, int first, int steps = kSteps, std::uint32_t robot = 0) {
  msg::ForceTrace chunk;
  dds::start_chunk(chunk, robot, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(first));
  for (int r = 0; r < dds::chunk_states(first, steps); ++r) dds::append_force(chunk, recorded_force(k, first + r));
  return chunk;
}

msg::PlantTrace plant_chunk(int k, int first, int steps = kSteps) {
  msg::PlantTrace chunk;
  dds::start_chunk(chunk, 0, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(first));
  for (int r = 0; r < dds::chunk_states(first, steps); ++r)
    dds::append_state(chunk, Vec6::Zero(), Vec6::Zero(), recorded_true_force(k, first + r));
  for (int r = 0; r < dds::chunk_commands(first, steps); ++r)
    dds::append_command(chunk, Vec3::Zero(), Vec3::Zero(), false);
  return chunk;
}

/// An MCAP file being written, removed with the object.
class Recording {
 public:
  explicit Recording(const std::string& force_schema = "mrlc::msg::ForceTrace",
                     const std::string& force_topic = "mrlc/robot0/force_trace")
      : path_(testing::TempDir() + "recorded_readings_" + std::to_string(getpid()) + "_" +
              testing::UnitTest::GetInstance()->current_test_info()->name() + "_" + std::to_string(++files_) +
              ".mcap") {
    writer_.open(path_);
    force_channel_ = writer_.add_channel(force_schema.empty() ? 0 : writer_.add_schema(force_schema, "omgidl", "idl"),
                                         force_topic, "cdr");
  }
  ~Recording() { std::remove(path_.c_str()); }

  void add(const msg::ForceTrace& chunk) { add_bytes(force_channel_, serialized<msg::ForceTracePubSubType>(chunk)); }
  void add(const msg::PlantTrace& chunk) {
    if (!plant_channel_) {
      plant_channel_ = writer_.add_channel(writer_.add_schema("mrlc::msg::PlantTrace", "omgidl", "idl"),
                                           "mrlc/robot0/plant_trace", "cdr");
    }
    add_bytes(*plant_channel_, serialized<msg::PlantTracePubSubType>(chunk));
  }
  void add_bytes(std::uint16_t channel, const std::vector<std::uint8_t>& bytes) {
    ++time_;
    writer_.add_message(channel, static_cast<std::uint32_t>(time_), time_, time_, bytes.data(), bytes.size());
  }
  /// Every chunk of trials 0 .. trials - 1 of N = steps, force and (with plant) plant traces.
  void add_trials(int trials, int steps = kSteps, bool plant = true) {
    for (int k = 0; k < trials; ++k)
      for (int first = 0; first <= steps; first += dds::kTraceChunkSteps) {
        add(force_chunk(k, first, steps));
        if (plant) add(plant_chunk(k, first, steps));
      }
  }
  std::uint16_t force_channel() const { return force_channel_; }
  const std::string& close() {
    if (writer_.is_open()) writer_.close();
    return path_;
  }

 private:
  static inline int files_ = 0;
  std::string path_;
  mcap::Writer writer_;
  std::uint16_t force_channel_ = 0;
  std::optional<std::uint16_t> plant_channel_;
  std::uint64_t time_ = 0;
};

Needs needs(int trials = kTrials, int steps = kSteps) { return {0, trials, steps}; }

/// The message the file is refused with, or "(accepted)".
std::string refusal(const std::string& path, const Needs& n = needs()) {
  try {
    RecordedRun::load(path, n);
  } catch (const RecordingError& e) {
    return e.what();
  }
  return "(accepted)";
}

#define EXPECT_CONTAINS(text, part) EXPECT_NE((text).find(part), std::string::npos) << "in: " << (text)

TEST(RecordedRun, LookupIsWhatWasRecordedBitForBit) {
  Recording file;
  // The chunks out of order, one of them twice (a sample the recorder got again): the order is the chunks'.
  for (int k = kTrials - 1; k >= 0; --k) {
    file.add(force_chunk(k, 128));
    file.add(force_chunk(k, 0));
    file.add(plant_chunk(k, 0));
    file.add(plant_chunk(k, 128));
  }
  file.add(force_chunk(1, 128));
  const RecordedRun run = RecordedRun::load(file.close(), needs());
  EXPECT_EQ(run.trials(), kTrials);
  EXPECT_EQ(run.steps(), kSteps);
  ASSERT_TRUE(run.has_plant_trace());
  for (int k = 0; k < kTrials; ++k)
    for (int j = 0; j <= kSteps; ++j) {
      ASSERT_EQ(run.measured(k, j), recorded_force(k, j)) << "trial " << k << ", step " << j;
      ASSERT_NE(run.true_force(k, j), nullptr);
      ASSERT_EQ(*run.true_force(k, j), recorded_true_force(k, j)) << "trial " << k << ", step " << j;
    }
}

TEST(RecordedReadings, MeasureReadsTheRecordingWhateverTheTrueForce) {
  Recording file;
  file.add_trials(kTrials);
  RecordedReadings readings(std::make_shared<const RecordedRun>(RecordedRun::load(file.close(), needs())));
  for (int k = 0; k < kTrials; ++k) {
    readings.start_trial(k);
    for (int j = 0; j <= kSteps; ++j) {
      ASSERT_EQ(readings.measure(Vec3(100.0, -5.0, k), k, j), recorded_force(k, j)) << "trial " << k << ", step " << j;
      ASSERT_EQ(readings.measure(recorded_true_force(k, j), k, j), recorded_force(k, j));
    }
  }
  EXPECT_TRUE(readings.measure(Vec3::Zero(), kTrials, 0).hasNaN()) << "a trial the recording was not loaded for";
  EXPECT_TRUE(readings.measure(Vec3::Zero(), 0, kSteps + 1).hasNaN()) << "a step beyond N";
  EXPECT_EQ(readings.comparison().outside, 2u);
  EXPECT_CONTAINS(readings.summary(), "2 readings asked for outside the recording");
}

TEST(RecordedReadings, CountsTheStepsWhoseTrueForceIsNotTheRecordedOne) {
  Recording file;
  file.add_trials(kTrials);
  const RecordedReadings readings(std::make_shared<const RecordedRun>(RecordedRun::load(file.close(), needs())));
  RecordedReadings copy = readings;                // what ForceSensorNode measures with
  for (int attempt = 0; attempt < 2; ++attempt) {  // trial 0 measured again counts once
    for (int j = 0; j <= kSteps; ++j) {
      Vec3 f = recorded_true_force(0, j);
      if (j == 5) f[0] += 0.5;
      if (j == 130) f[2] = std::nextafter(f[2], 1e9);  // one ulp is another force
      copy.measure(f, 0, j);
    }
  }
  for (int j = 0; j < 10; ++j) copy.measure(recorded_true_force(1, j), 1, j);
  const Comparison c = readings.comparison();  // the original sees the copy's counts
  EXPECT_EQ(c.steps, kSteps + 1u + 10u);
  EXPECT_EQ(c.differing, 2u);
  EXPECT_EQ(c.not_compared, 0u);
  EXPECT_EQ(c.first_trial, 0);
  EXPECT_EQ(c.first_step, 5);
  EXPECT_DOUBLE_EQ(c.largest_difference, 0.5);
  EXPECT_CONTAINS(readings.summary(), "differed from the recording's at 2 of 211 steps compared");
  EXPECT_CONTAINS(readings.summary(), "another motion");

  RecordedReadings same(std::make_shared<const RecordedRun>(RecordedRun::load(file.close(), needs())));
  for (int j = 0; j <= kSteps; ++j) same.measure(recorded_true_force(2, j), 2, j);
  EXPECT_EQ(same.comparison().differing, 0u);
  EXPECT_CONTAINS(same.summary(), "at 0 of 201 steps compared: the same motion");
}

TEST(RecordedReadings, WithoutPlantTraceTheTrueForcesAreNotCompared) {
  Recording file;
  file.add_trials(kTrials, kSteps, /*plant=*/false);
  const auto run = std::make_shared<const RecordedRun>(RecordedRun::load(file.close(), needs()));
  EXPECT_FALSE(run->has_plant_trace());
  EXPECT_EQ(run->true_force(0, 0), nullptr);
  EXPECT_CONTAINS(run->note(), "has no mrlc/robot0/plant_trace");
  RecordedReadings readings(run);
  for (int j = 0; j <= kSteps; ++j) EXPECT_EQ(readings.measure(Vec3::Zero(), 1, j), recorded_force(1, j));
  EXPECT_EQ(readings.comparison().steps, kSteps + 1u);
  EXPECT_EQ(readings.comparison().not_compared, kSteps + 1u);
  EXPECT_EQ(readings.comparison().differing, 0u);
  EXPECT_CONTAINS(readings.summary(), "not compared");
}

TEST(RecordedRun, FewerTrialsNeededIsAccepted) {
  Recording file;
  file.add_trials(kTrials);
  EXPECT_EQ(refusal(file.close(), needs(1)), "(accepted)");
  EXPECT_EQ(RecordedRun::load(file.close(), needs(2)).trials(), 2);
}

TEST(RecordedRun, ATrialMissingIsRefused) {
  Recording file;
  file.add_trials(kTrials);
  const std::string& path = file.close();
  EXPECT_EQ(refusal(path, needs(kTrials)), "(accepted)");
  EXPECT_EQ(refusal(path, needs(kTrials + 1)),
            path + " holds trials 0-2 of 201 steps; this run needs 4 trials of 201 steps (N = 200)");
}

TEST(RecordedRun, AChunkMissingIsRefused) {
  Recording file;
  for (int k = 0; k < kTrials; ++k) {
    file.add(force_chunk(k, 0));
    if (k != 1) file.add(force_chunk(k, 128));
  }
  const std::string& path = file.close();
  EXPECT_EQ(refusal(path, needs(1)), "(accepted)");
  EXPECT_EQ(refusal(path, needs(2)), path +
                                         " holds trial 0 of 201 steps, trial 1 with steps 0-127 only, trial 2 of 201 "
                                         "steps; this run needs 2 trials of 201 steps (N = 200)");
}

TEST(RecordedRun, AnotherNIsRefused) {
  Recording file;
  file.add_trials(kTrials);
  const std::string& path = file.close();
  EXPECT_EQ(refusal(path, needs(kTrials, kSteps)), "(accepted)");
  EXPECT_EQ(refusal(path, needs(kTrials, 300)),
            path + " holds trials 0-2 of 201 steps; this run needs 3 trials of 301 steps (N = 300)");
  EXPECT_EQ(refusal(path, needs(kTrials, 199)),
            path + " holds trials 0-2 of 201 steps; this run needs 3 trials of 200 steps (N = 199)");
  EXPECT_EQ(refusal(path, needs(kTrials, 127)),  // a trial of 128 states: one full chunk
            path + " holds trials 0-2 of 201 steps; this run needs 3 trials of 128 steps (N = 127)");
}

TEST(RecordedRun, ANonFiniteValueIsRefused) {
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Recording file;
    file.add_trials(2);
    msg::ForceTrace chunk = force_chunk(2, 128);
    chunk.force()[3 * 12 + 1] = bad;  // step 140, joint 2
    file.add(chunk);
    file.add(force_chunk(2, 0));
    const std::string& path = file.close();
    const std::string why = refusal(path);
    EXPECT_EQ(why, path + ": message 5 of mrlc/robot0/force_trace (trial 2, step 128): a non-finite force (" +
                       (std::isnan(bad) ? "nan" : "inf") + ") at step 140");
    EXPECT_CONTAINS(refusal(path, needs(2)), "a non-finite force") << "a trial not needed is still checked";
  }
  Recording file;
  file.add_trials(kTrials);
  msg::PlantTrace plant = plant_chunk(1, 0);
  plant.force_true()[0] = std::numeric_limits<double>::quiet_NaN();
  file.add(plant);
  EXPECT_CONTAINS(refusal(file.close()), "(trial 1, step 0): a non-finite true force (nan) at step 0");
}

TEST(RecordedRun, TheWrongSchemaIsRefused) {
  {
    Recording file("mrlc::msg::ForceMeasurement");
    file.add_trials(kTrials);
    EXPECT_EQ(refusal(file.close()), file.close() +
                                         ": channel mrlc/robot0/force_trace has schema "
                                         "'mrlc::msg::ForceMeasurement', not mrlc::msg::ForceTrace");
  }
  {
    Recording file("");  // recorded without a schema (no TypeObject, no --idl)
    file.add_trials(kTrials);
    EXPECT_EQ(refusal(file.close()),
              file.close() + ": channel mrlc/robot0/force_trace has no schema, not mrlc::msg::ForceTrace");
  }
}

TEST(RecordedRun, AnotherRobotsRecordingIsRefused) {
  Recording file("mrlc::msg::ForceTrace", "mrlc/robot1/force_trace");
  for (int k = 0; k < kTrials; ++k)
    for (int first : {0, 128}) file.add(force_chunk(k, first, kSteps, 1));
  const std::string& path = file.close();
  EXPECT_EQ(refusal(path), path + ": no channel mrlc/robot0/force_trace (it holds mrlc/robot1/force_trace)");
  EXPECT_EQ(refusal(path, {1, kTrials, kSteps}), "(accepted)");
  Recording mislabelled;  // robot 1's chunks on robot 0's topic
  mislabelled.add(force_chunk(0, 0, kSteps, 1));
  EXPECT_CONTAINS(refusal(mislabelled.close()), "(trial 0, step 0): a chunk of another robot");
}

TEST(RecordedRun, AConflictingDuplicateIsRefused) {
  Recording file;
  file.add_trials(kTrials);
  msg::ForceTrace other = force_chunk(1, 128);
  other.force()[7] = std::nextafter(other.force()[7], 1e9);  // one ulp
  file.add(other);
  const std::string& path = file.close();
  // Messages are counted per channel: trial 1, step 128 is the 4th force_trace message, the repeat the 7th.
  EXPECT_EQ(refusal(path, needs(1)),
            path +
                ": trial 1, steps 128-200 of mrlc/robot0/force_trace recorded twice with different values "
                "(messages 4 and 7)");
}

TEST(RecordedRun, AnUndecodableMessageIsRefused) {
  Recording file;
  file.add_trials(kTrials);
  std::vector<std::uint8_t> bytes = serialized<msg::ForceTracePubSubType>(force_chunk(0, 0));
  bytes.resize(40);  // cut inside the force sequence
  file.add_bytes(file.force_channel(), bytes);
  const std::string& path = file.close();
  EXPECT_EQ(refusal(path),
            path + ": message 7 of mrlc/robot0/force_trace (40 bytes) does not decode as mrlc::msg::ForceTrace");
}

TEST(RecordedRun, AChunkOutOfRangeIsRefused) {
  Recording file;
  file.add_trials(kTrials);
  msg::ForceTrace chunk = force_chunk(0, 0);
  chunk.step(100);
  file.add(chunk);
  EXPECT_CONTAINS(refusal(file.close()),
                  "message 7 of mrlc/robot0/force_trace (trial 0, step 100): the chunk does not start at a multiple "
                  "of TRACE_CHUNK_STEPS");
}

TEST(RecordedRun, APlantTraceChunkOfAnotherShapeIsRefused) {
  Recording file;
  file.add_trials(kTrials);
  msg::PlantTrace plant = plant_chunk(2, 128);
  plant.held().push_back(0);  // one command more than the chunk has
  file.add(plant);
  const std::string& path = file.close();
  EXPECT_EQ(refusal(path, needs(2)), "(accepted)") << "a trial not used";
  EXPECT_EQ(refusal(path), path +
                               ": message 7 of mrlc/robot0/plant_trace (trial 2, step 128): command sequences "
                               "of the wrong length for the chunk");
}

TEST(RecordedRun, NotAnMcapFileIsRefusedNamingIt) {
  const std::string path = testing::TempDir() + "recorded_readings_" + std::to_string(getpid()) + ".csv";
  std::ofstream(path) << "n1,n2,n3\n0,0,0\n";
  try {
    RecordedRun::load(path, needs());
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_CONTAINS(std::string(e.what()), path);
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace mrlc::force_replay
