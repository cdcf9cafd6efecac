// The files of a run directory (run_files.h): refusing to overwrite a run, unique default names, the CSV
// headers, bit-exact round trips of the numbers through text, and the rows of steps.csv against the record
// of a real (short) trial.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mrlc/config.h"
#include "mrlc/experiment.h"
#include "mrlc/run_files.h"
#include "mrlc/types.h"

namespace {

namespace fs = std::filesystem;
using mrlc::Vec3;
using mrlc::Vec6;

const std::vector<std::string> kSummaryHeader = {"trial",
                                                 "w_inf_1",
                                                 "w_inf_2",
                                                 "w_inf_3",
                                                 "e_inf_1",
                                                 "e_inf_2",
                                                 "e_inf_3",
                                                 "f_max",
                                                 "contact_first_step",
                                                 "contact_last_step",
                                                 "p_bar",
                                                 "w_true_inf_1",
                                                 "w_true_inf_2",
                                                 "w_true_inf_3"};

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> read_lines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// Parses a whole field as a double; fails the test if anything is left over.
double parse(const std::string& field) {
  const char* begin = field.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  EXPECT_EQ(static_cast<std::size_t>(end - begin), field.size()) << "not a number: \"" << field << "\"";
  return value;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// A fresh temporary directory per test, removed after it.
class RunFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "mrlc_run_files_test.XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr) << "cannot create a temporary directory";
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code error;
    fs::remove_all(dir_, error);
  }
  fs::path dir_;
};

// ---------------------------------------------------------------------------------------------------------
// Run directories.

TEST_F(RunFiles, CreateRunDirectoryMakesNestedDirectories) {
  const fs::path run = dir_ / "a" / "b" / "run";
  mrlc::create_run_directory(run);
  EXPECT_TRUE(fs::is_directory(run));
}

TEST_F(RunFiles, CreateRunDirectoryAcceptsAnExistingEmptyDirectory) {
  const fs::path run = dir_ / "empty";
  fs::create_directory(run);
  EXPECT_NO_THROW(mrlc::create_run_directory(run));
}

TEST_F(RunFiles, CreateRunDirectoryRefusesAnExistingSummaryAndLeavesItUntouched) {
  const fs::path run = dir_ / "run";
  fs::create_directory(run);
  const std::string content = "trial,w_inf_1\n0,0.5\n1,0.25\n\x01\xff no trailing newline";
  {
    std::ofstream out(run / "summary.csv", std::ios::binary);
    out << content;
  }
  EXPECT_THROW(mrlc::create_run_directory(run), std::runtime_error);
  EXPECT_EQ(read_file(run / "summary.csv"), content);  // byte for byte
  EXPECT_EQ(fs::file_size(run / "summary.csv"), content.size());
}

TEST_F(RunFiles, CreateRunDirectoryRefusesAnExistingStepsFile) {
  const fs::path run = dir_ / "run";
  fs::create_directory(run);
  const std::string content = "trial,step\n0,0\n";
  {
    std::ofstream out(run / "steps.csv", std::ios::binary);
    out << content;
  }
  EXPECT_THROW(mrlc::create_run_directory(run), std::runtime_error);
  EXPECT_EQ(read_file(run / "steps.csv"), content);
}

TEST_F(RunFiles, CreateRunDirectoryErrorNamesTheDirectory) {
  const fs::path run = dir_ / "named_run";
  fs::create_directory(run);
  std::ofstream(run / "summary.csv") << "x\n";
  try {
    mrlc::create_run_directory(run);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("named_run"), std::string::npos) << e.what();
  }
}

TEST_F(RunFiles, DefaultRunDirectoryGivesDistinctNames) {
  const fs::path first = mrlc::default_run_directory(dir_);
  EXPECT_EQ(first.parent_path(), dir_);
  EXPECT_FALSE(fs::exists(first));
  fs::create_directories(first);
  const fs::path second = mrlc::default_run_directory(dir_);
  EXPECT_NE(second, first);
  EXPECT_EQ(second.parent_path(), dir_);
  EXPECT_FALSE(fs::exists(second));
  fs::create_directories(second);
  const fs::path third = mrlc::default_run_directory(dir_);
  EXPECT_NE(third, first);
  EXPECT_NE(third, second);
  EXPECT_FALSE(fs::exists(third));
}

// ---------------------------------------------------------------------------------------------------------
// summary.csv.

TEST_F(RunFiles, SummaryHeaderIsExact) {
  const fs::path path = dir_ / "summary.csv";
  { mrlc::SummaryWriter writer(path); }
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0],
            "trial,w_inf_1,w_inf_2,w_inf_3,e_inf_1,e_inf_2,e_inf_3,f_max,contact_first_step,contact_last_step,"
            "p_bar,w_true_inf_1,w_true_inf_2,w_true_inf_3");
  EXPECT_EQ(split(lines[0]), kSummaryHeader);
}

TEST_F(RunFiles, SummaryHeaderAppendsExtraColumns) {
  const fs::path path = dir_ / "summary.csv";
  { mrlc::SummaryWriter writer(path, {"lifted_peak_growth", "lifted_horizon_ratio"}); }
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0],
            "trial,w_inf_1,w_inf_2,w_inf_3,e_inf_1,e_inf_2,e_inf_3,f_max,contact_first_step,contact_last_step,"
            "p_bar,w_true_inf_1,w_true_inf_2,w_true_inf_3,lifted_peak_growth,lifted_horizon_ratio");
}

// Values that a fixed-precision printf would not round-trip.
const std::vector<double> kAwkward = {0.1,
                                      1e-300,
                                      -2.5e17,
                                      5e-324,  // the smallest subnormal
                                      1.0 / 3.0,
                                      3.14159265358979323846,
                                      std::numeric_limits<double>::max(),
                                      std::numeric_limits<double>::min(),
                                      -std::numeric_limits<double>::epsilon(),
                                      123456789.123456789,
                                      0.30000000000000004,
                                      -0.0,
                                      2.2250738585072009e-308,  // largest subnormal
                                      9007199254740993.0,       // 2^53 + 1, rounds to 2^53
                                      1e23,
                                      -7.0};

mrlc::TrialSummary awkward_summary(std::size_t offset) {
  auto v = [&](std::size_t i) { return kAwkward[(offset + i) % kAwkward.size()]; };
  mrlc::TrialSummary s;
  s.trial = static_cast<int>(offset);
  s.w_inf = Vec3(v(0), v(1), v(2));
  s.e_inf = Vec3(v(3), v(4), v(5));
  s.f_max = v(6);
  s.contact_first_step = static_cast<int>(offset) - 1;  // -1 (no contact) for the first row
  s.contact_last_step = 719 - static_cast<int>(offset);
  s.p_bar = v(7);
  s.w_true_inf = Vec3(v(8), v(9), v(10));
  return s;
}

TEST_F(RunFiles, SummaryValuesRoundTripBitExactly) {
  const fs::path path = dir_ / "summary.csv";
  std::vector<mrlc::TrialSummary> written;
  std::vector<std::vector<double>> extras;
  {
    mrlc::SummaryWriter writer(path, {"extra_a", "extra_b"});
    for (std::size_t k = 0; k < kAwkward.size(); ++k) {
      written.push_back(awkward_summary(k));
      extras.push_back({kAwkward[(k + 11) % kAwkward.size()], kAwkward[(k + 12) % kAwkward.size()]});
      writer.write(written.back(), extras.back());
    }
  }
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 1 + written.size());
  for (std::size_t k = 0; k < written.size(); ++k) {
    const auto fields = split(lines[k + 1]);
    ASSERT_EQ(fields.size(), kSummaryHeader.size() + 2) << lines[k + 1];
    const mrlc::TrialSummary& s = written[k];
    const std::vector<double> expected = {static_cast<double>(s.trial),
                                          s.w_inf[0],
                                          s.w_inf[1],
                                          s.w_inf[2],
                                          s.e_inf[0],
                                          s.e_inf[1],
                                          s.e_inf[2],
                                          s.f_max,
                                          static_cast<double>(s.contact_first_step),
                                          static_cast<double>(s.contact_last_step),
                                          s.p_bar,
                                          s.w_true_inf[0],
                                          s.w_true_inf[1],
                                          s.w_true_inf[2],
                                          extras[k][0],
                                          extras[k][1]};
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const double value = parse(fields[c]);
      EXPECT_EQ(value, expected[c]) << "row " << k << " column " << c << ": \"" << fields[c] << "\"";
      EXPECT_TRUE(same_bits(value, expected[c])) << "row " << k << " column " << c << ": \"" << fields[c] << "\"";
    }
    // The integer columns are written as integers.
    EXPECT_EQ(fields[0], std::to_string(s.trial));
    EXPECT_EQ(fields[8], std::to_string(s.contact_first_step));
    EXPECT_EQ(fields[9], std::to_string(s.contact_last_step));
  }
}

TEST_F(RunFiles, SummaryRowIsOnDiskAfterEachWrite) {
  // Each trial is flushed: a crash loses at most the trial in flight.
  const fs::path path = dir_ / "summary.csv";
  mrlc::SummaryWriter writer(path);
  writer.write(awkward_summary(0));
  EXPECT_EQ(read_lines(path).size(), 2u);
  writer.write(awkward_summary(1));
  EXPECT_EQ(read_lines(path).size(), 3u);
}

// ---------------------------------------------------------------------------------------------------------
// steps.csv, from the record of a real short trial.

std::vector<std::string> expected_steps_header() {
  std::vector<std::string> header = {"trial", "step"};
  for (const char* name : {"theta_d", "theta_dot_d", "theta", "theta_dot", "f", "f_true", "u", "m", "w"})
    for (int i = 1; i <= 3; ++i) header.push_back(std::string(name) + "_" + std::to_string(i));
  return header;
}

constexpr int kSteps = 10;

mrlc::Config short_config() {
  mrlc::Config config;
  config.task.steps = kSteps;
  // Noise on the force sensor so that f (measured) and f_true differ, and a backward-difference velocity so
  // that the measured state differs from the true one.
  mrlc::ForceNoiseStage noise;
  noise.model = mrlc::ForceNoiseStage::Model::kUniform;
  noise.bound_N = 0.5;
  config.force_noise = {noise};
  config.measurement.velocity = mrlc::MeasurementConfig::Velocity::kBackwardDifference;
  return config;
}

// A feedforward that differs per step and per joint, so a swapped index shows.
mrlc::FeedforwardProfile distinct_feedforward(int steps) {
  mrlc::FeedforwardProfile m;
  for (int j = 0; j < steps; ++j) m.emplace_back(0.1 * j + 0.01, -0.2 * j - 0.02, 0.3 * j + 0.03);
  return m;
}

double expected_value(const mrlc::TrialRecord& r, const std::string& column, std::size_t j) {
  if (column == "trial") return r.trial;
  if (column == "step") return static_cast<double>(j);
  const std::size_t cut = column.rfind('_');
  const std::string name = column.substr(0, cut);
  const int i = std::stoi(column.substr(cut + 1)) - 1;
  if (name == "theta_d") return r.desired[j][i];
  if (name == "theta_dot_d") return r.desired[j][i + 3];
  if (name == "theta") return r.measured[j][i];
  if (name == "theta_dot") return r.measured[j][i + 3];
  if (name == "f") return r.force_measured[j][i];
  if (name == "f_true") return r.force_true[j][i];
  if (name == "u") return r.command[j][i];
  if (name == "m") return r.feedforward[j][i];
  if (name == "w") return r.impedance_error[j][i + 3];  // velocity rows of (48): w_hat_2 of (52)
  ADD_FAILURE() << "unexpected column " << column;
  return 0.0;
}

class RunFilesSteps : public RunFiles {
 protected:
  void SetUp() override {
    RunFiles::SetUp();
    mrlc::Experiment experiment(short_config());
    experiment.run_trial(0, distinct_feedforward(kSteps), first_);
    experiment.run_trial(1, distinct_feedforward(kSteps), second_);
  }
  mrlc::TrialRecord first_, second_;
};

TEST_F(RunFilesSteps, RecordIsTheExpectedShape) {
  ASSERT_EQ(first_.steps(), kSteps);
  ASSERT_EQ(first_.desired.size(), static_cast<std::size_t>(kSteps) + 1);
  // The signals the test tells apart must differ, or a swapped column could pass unnoticed.
  EXPECT_NE(first_.force_measured[0], first_.force_true[0]);
  EXPECT_NE(mrlc::position(first_.measured[1]), mrlc::position(first_.desired[1]));
}

TEST_F(RunFilesSteps, HeaderAndRowCounts) {
  const fs::path path = dir_ / "steps.csv";
  {
    mrlc::StepsWriter writer(path);
    writer.write(first_);
    EXPECT_EQ(read_lines(path).size(), 1u + kSteps);  // flushed after the trial
    writer.write(second_);
  }
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 1u + 2u * kSteps);
  const auto header = split(lines[0]);
  EXPECT_EQ(header, expected_steps_header());
  for (std::size_t n = 1; n < lines.size(); ++n) {
    const auto fields = split(lines[n]);
    EXPECT_EQ(fields.size(), header.size()) << "line " << n + 1 << ": " << lines[n];
    ASSERT_GE(fields.size(), 2u);
    EXPECT_EQ(fields[0], n <= kSteps ? "0" : "1") << "line " << n + 1;
    EXPECT_EQ(fields[1], std::to_string((n - 1) % kSteps)) << "line " << n + 1;
  }
}

TEST_F(RunFilesSteps, RowValuesEqualTheRecord) {
  const fs::path path = dir_ / "steps.csv";
  {
    mrlc::StepsWriter writer(path);
    writer.write(first_);
    writer.write(second_);
  }
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 1u + 2u * kSteps);
  const auto header = split(lines[0]);
  ASSERT_EQ(header, expected_steps_header());
  for (std::size_t n = 1; n < lines.size(); ++n) {
    const mrlc::TrialRecord& record = n <= kSteps ? first_ : second_;
    const std::size_t j = (n - 1) % kSteps;
    const auto fields = split(lines[n]);
    ASSERT_EQ(fields.size(), header.size());
    for (std::size_t c = 0; c < header.size(); ++c) {
      const double expected = expected_value(record, header[c], j);
      const double value = parse(fields[c]);
      EXPECT_TRUE(same_bits(value, expected)) << header[c] << " at trial " << record.trial << " step " << j << ": file "
                                              << fields[c] << ", record " << expected;
    }
  }
}

TEST_F(RunFilesSteps, NamedColumnsSpotCheck) {
  const fs::path path = dir_ / "steps.csv";
  {
    mrlc::StepsWriter writer(path);
    writer.write(first_);
  }
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 1u + kSteps);
  const auto header = split(lines[0]);
  std::map<std::string, std::size_t> column;
  for (std::size_t c = 0; c < header.size(); ++c) column[header[c]] = c;
  for (std::size_t j = 0; j < static_cast<std::size_t>(kSteps); ++j) {
    const auto fields = split(lines[j + 1]);
    ASSERT_EQ(fields.size(), header.size());
    EXPECT_EQ(parse(fields[column.at("theta_d_1")]), first_.desired[j][0]);
    EXPECT_EQ(parse(fields[column.at("theta_dot_d_2")]), first_.desired[j][4]);
    EXPECT_EQ(parse(fields[column.at("theta_3")]), first_.measured[j][2]);
    EXPECT_EQ(parse(fields[column.at("theta_dot_1")]), first_.measured[j][3]);
    EXPECT_EQ(parse(fields[column.at("f_2")]), first_.force_measured[j][1]);
    EXPECT_EQ(parse(fields[column.at("f_true_1")]), first_.force_true[j][0]);
    EXPECT_EQ(parse(fields[column.at("u_2")]), first_.command[j][1]);
    EXPECT_EQ(parse(fields[column.at("m_3")]), first_.feedforward[j][2]);
    EXPECT_EQ(parse(fields[column.at("w_2")]), first_.impedance_error[j][4]);
  }
}

TEST_F(RunFiles, WriteTextFileWritesTheTextWhole) {
  const fs::path path = dir_ / "config.yaml";
  const std::string text = "robot: seiko_tt3000\nplant:\n  viscous_friction: [20.0, 2.0, 1.0]\n";
  mrlc::write_text_file(path, text);
  EXPECT_EQ(read_file(path), text);
  mrlc::write_text_file(path, "short\n");  // replaces, does not append
  EXPECT_EQ(read_file(path), "short\n");
}

TEST_F(RunFiles, WriteTextFileThrowsWhenItCannotWrite) {
  EXPECT_THROW(mrlc::write_text_file(dir_ / "missing_dir" / "x.txt", "x"), std::runtime_error);
}

// ---------------------------------------------------------------------------------------------------------
// The run directory's lock: one writer at a time.

TEST_F(RunFiles, ASecondWriterOfARunDirectoryIsRefusedNamingTheHolderUntilItLetsGo) {
  const fs::path run = dir_ / "run";
  std::optional<mrlc::RunDirectoryLock> first;
  first.emplace(run, "mrlc_first");
  ASSERT_TRUE(fs::is_directory(run)) << "the lock creates its directory";
  try {
    mrlc::RunDirectoryLock second(run, "mrlc_second");
    ADD_FAILURE() << "a second writer took the lock";
  } catch (const mrlc::RunDirectoryBusy& e) {
    const std::string text = e.what();
    EXPECT_NE(text.find("is in use by mrlc_first (pid " + std::to_string(::getpid()) + " on host "), std::string::npos)
        << text;
    EXPECT_NE(text.find("choose another --out"), std::string::npos) << text;
  }
  first.reset();
  EXPECT_NO_THROW(mrlc::RunDirectoryLock again(run, "mrlc_second")) << "released with its holder";
}

TEST_F(RunFiles, ALockLeftByAKilledWriterIsTakenOverAndRenamed) {
  const fs::path run = dir_ / "run";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    mrlc::RunDirectoryLock held(run, "mrlc_killed");
    ::raise(SIGKILL);  // dies holding it, as a kill -9 leaves it
    std::_Exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_NE(read_file(run / mrlc::RunDirectoryLock::kFileName).find("program: mrlc_killed"), std::string::npos);
  mrlc::RunDirectoryLock taken(run, "mrlc_next");
  const std::string text = read_file(run / mrlc::RunDirectoryLock::kFileName);
  EXPECT_NE(text.find("program: mrlc_next\npid: " + std::to_string(::getpid()) + "\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("mrlc_killed"), std::string::npos) << text;
}

// ---------------------------------------------------------------------------------------------------------
// Durability: what a power cut needs, in its order. A crash test cannot see a missing fsync (the page cache
// survives a SIGKILL), so the disk steps are observed instead.

std::vector<std::string> disk_steps;  // "<step> <file name>", in order

void record_disk_step(mrlc::DiskStep step, const fs::path& path) {
  disk_steps.push_back(std::string(mrlc::to_string(step)) + " " + path.filename().string());
}

class Durability : public RunFiles {
 protected:
  void SetUp() override {
    RunFiles::SetUp();
    disk_steps.clear();
    mrlc::set_disk_step_observer(record_disk_step);
  }
  void TearDown() override {
    mrlc::set_disk_step_observer(nullptr);
    RunFiles::TearDown();
  }
  /// The steps so far, then forgets them.
  std::vector<std::string> take() { return std::exchange(disk_steps, {}); }
};

using Steps = std::vector<std::string>;

TEST_F(Durability, AReplacedFileIsWrittenAndSyncedBeforeTheRenameAndItsDirectorySyncedAfter) {
  const fs::path run = dir_ / "run";
  fs::create_directories(run);
  mrlc::write_text_file(run / "config.yaml", "a: 1\n");
  EXPECT_EQ(take(), (Steps{"write config.yaml", "fsync config.yaml", "rename config.yaml", "fsync directory run"}));
}

TEST_F(Durability, ACsvRowIsSyncedAtEachCommitAndANewFilesNameOnce) {
  const fs::path path = dir_ / "table.csv";
  mrlc::CsvWriter csv(path, {"a", "b"});
  EXPECT_EQ(take(), (Steps{"write table.csv", "fsync table.csv", "fsync directory " + dir_.filename().string()}))
      << "the header, then the new name";
  csv.add(1).add(2.5);
  csv.end_row();
  EXPECT_EQ(take(), Steps{}) << "nothing reaches the disk before commit()";
  csv.commit();
  EXPECT_EQ(take(), (Steps{"write table.csv", "fsync table.csv"}));
  csv.commit();
  EXPECT_EQ(take(), Steps{}) << "nothing pending, nothing written";
  mrlc::CsvWriter again(path, {"a", "b"}, /*append=*/true);
  EXPECT_EQ(take(), Steps{}) << "a file continued is already on disk, name and header";
}

TEST_F(Durability, ATrialsStepsAreOnDiskBeforeItsSummaryRow) {
  mrlc::TrialFiles files(dir_, {}, /*steps=*/true, /*append=*/false);
  take();
  mrlc::TrialRecord record;
  record.resize(3);
  record.trial = 0;
  mrlc::TrialSummary summary;
  files.write(record, summary);
  EXPECT_EQ(take(), (Steps{"write steps.csv", "fsync steps.csv", "write summary.csv", "fsync summary.csv"}));
}

TEST_F(Durability, TheLearnersCommitIsARenameWhoseDirectoryIsSynced) {
  mrlc::LearnerState state;
  state.next_trial = 4;
  state.feedforward.assign(2, Vec3(1, 2, 3));
  state.save_pending(dir_);
  take();
  ASSERT_TRUE(mrlc::LearnerState::commit_pending(dir_));
  EXPECT_EQ(take(), (Steps{"rename learner_state.csv", "fsync directory " + dir_.filename().string()}));
}

TEST_F(Durability, AKeptFileIsRenamedAndItsDirectorySynced) {
  mrlc::write_text_file(dir_ / "launch.yaml", "x\n");
  take();
  mrlc::keep_until_trial(dir_, "launch.yaml", 3);
  EXPECT_EQ(take(), (Steps{"rename launch.until-trial-3.yaml", "fsync directory " + dir_.filename().string()}));
}

TEST_F(Durability, ANewRunDirectorysNameIsSynced) {
  mrlc::create_run_directory(dir_ / "runs" / "r1");
  EXPECT_EQ(take(), Steps{"fsync directory runs"});
}

// ---------------------------------------------------------------------------------------------------------
// Crash consistency: a trial is written whole or not at all, and an interrupted run's files are made to agree.

/// Files larger than `bytes` cannot be written while it lives (RLIMIT_FSIZE, SIGXFSZ ignored): writes fail
/// with EFBIG as they would with ENOSPC on a full disk.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    previous_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limit = saved_;
    limit.rlim_cur = bytes;
    EXPECT_EQ(setrlimit(RLIMIT_FSIZE, &limit), 0);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, previous_);
  }

 private:
  rlimit saved_{};
  void (*previous_)(int) = nullptr;
};

mrlc::TrialSummary summary_of(const mrlc::TrialRecord& record) {
  mrlc::TrialSummary s = awkward_summary(record.trial);
  s.trial = record.trial;
  return s;
}

class RunRecovery : public RunFilesSteps {
 protected:
  /// The files of a run that recorded trials 0 and 1, written without interruption.
  void write_both(const fs::path& dir) {
    fs::create_directories(dir);
    mrlc::TrialFiles files(dir, {}, true, false);
    files.write(first_, summary_of(first_));
    files.write(second_, summary_of(second_));
  }
  mrlc::LearnerState state(int next) const { return {next, distinct_feedforward(kSteps)}; }
};

TEST_F(RunRecovery, AWriteErrorLeavesTheTrialsBeforeWholeAndTheRunGoesOnAfterIt) {
  write_both(dir_ / "reference");
  {
    mrlc::TrialFiles files(dir_, {}, true, false);
    files.write(first_, summary_of(first_));
  }
  const std::string steps_after_first = read_file(dir_ / "steps.csv");
  const std::string summary_after_first = read_file(dir_ / "summary.csv");
  {
    mrlc::TrialFiles files(dir_, {}, true, true);
    FileSizeLimit full(steps_after_first.size() + 100);  // room for a part of trial 1's rows only
    try {
      files.write(second_, summary_of(second_));
      FAIL() << "the write should have failed";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("trial 1 not recorded"), std::string::npos) << what;
      EXPECT_NE(what.find("steps.csv"), std::string::npos) << what;
      EXPECT_NE(what.find("File too large"), std::string::npos) << what;
    }
  }
  // No half row, no summary without its steps.
  EXPECT_EQ(read_file(dir_ / "steps.csv"), steps_after_first);
  EXPECT_EQ(read_file(dir_ / "summary.csv"), summary_after_first);
  // Space again: the run goes on and gives the uninterrupted files.
  {
    mrlc::TrialFiles files(dir_, {}, true, true);
    files.write(second_, summary_of(second_));
  }
  EXPECT_EQ(read_file(dir_ / "steps.csv"), read_file(dir_ / "reference" / "steps.csv"));
  EXPECT_EQ(read_file(dir_ / "summary.csv"), read_file(dir_ / "reference" / "summary.csv"));
}

TEST_F(RunRecovery, ASummaryRowThatCannotBeWrittenTakesItsTrialsStepsBackOut) {
  // The steps of trial 1 reach the disk, then its summary row does not: steps.csv is cut back to trial 0.
  {
    mrlc::TrialFiles files(dir_, {}, true, false);
    files.write(first_, summary_of(first_));
  }
  // summary.csv made the larger file (rows appended after its header are not read back when appending), so
  // that a size limit between the two lets trial 1's steps in and stops its summary row.
  {
    std::ofstream pad(dir_ / "summary.csv", std::ios::app);
    pad << std::string(read_file(dir_ / "steps.csv").size() * 3, '#') << "\n";
  }
  const std::string steps_after_first = read_file(dir_ / "steps.csv");
  const std::string summary_before = read_file(dir_ / "summary.csv");
  ASSERT_GT(summary_before.size(), 2 * steps_after_first.size());
  {
    mrlc::TrialFiles files(dir_, {}, true, true);
    FileSizeLimit full(summary_before.size() + 10);  // room for all of trial 1's steps, not for a summary row
    try {
      files.write(second_, summary_of(second_));
      FAIL() << "the write should have failed";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("summary.csv"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(read_file(dir_ / "steps.csv"), steps_after_first) << "trial 1's steps without its summary row";
  EXPECT_EQ(read_file(dir_ / "summary.csv"), summary_before);
}

TEST_F(RunRecovery, WriteTextFileKeepsTheOldTextWhenTheNewCannotBeWritten) {
  const fs::path path = dir_ / "metadata.yaml";
  mrlc::write_text_file(path, "status: running\n");
  {
    FileSizeLimit full(8);
    EXPECT_THROW(mrlc::write_text_file(path, "status: completed, with a longer text\n"), std::runtime_error);
  }
  EXPECT_EQ(read_file(path), "status: running\n");
  EXPECT_FALSE(fs::exists(dir_ / "metadata.yaml.tmp"));
}

// A resume keeps the earlier part's file under the trial it resumes at; a second resume at the same trial
// (the first attempt recorded no trial) must not replace it: the first holds every trial before.
TEST_F(RunFiles, KeepUntilTrialNeverRenamesOverAKeptFile) {
  const auto put = [&](const std::string& text) { mrlc::write_text_file(dir_ / "run.mcap", text); };
  const auto text_of = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  put("part 1");
  EXPECT_EQ(mrlc::keep_until_trial(dir_, "run.mcap", 3), dir_ / "run.until-trial-3.mcap");
  put("attempt 2");
  EXPECT_EQ(mrlc::keep_until_trial(dir_, "run.mcap", 3), dir_ / "run.until-trial-3.2.mcap");
  put("attempt 3");
  EXPECT_EQ(mrlc::keep_until_trial(dir_, "run.mcap", 3), dir_ / "run.until-trial-3.3.mcap");
  put("part 2");
  EXPECT_EQ(mrlc::keep_until_trial(dir_, "run.mcap", 7), dir_ / "run.until-trial-7.mcap");
  EXPECT_EQ(text_of(dir_ / "run.until-trial-3.mcap"), "part 1");
  EXPECT_EQ(text_of(dir_ / "run.until-trial-3.2.mcap"), "attempt 2");
  EXPECT_EQ(text_of(dir_ / "run.until-trial-3.3.mcap"), "attempt 3");
  EXPECT_EQ(text_of(dir_ / "run.until-trial-7.mcap"), "part 2");
  EXPECT_FALSE(fs::exists(dir_ / "run.mcap"));
  mrlc::write_text_file(dir_ / "launch.yaml", "x");
  EXPECT_EQ(mrlc::keep_until_trial(dir_, "launch.yaml", 0), dir_ / "launch.until-trial-0.yaml");
}

TEST_F(RunRecovery, AnEmptyDirectoryStartsAtTrialZeroUnchanged) {
  const mrlc::ResumePoint point = mrlc::prepare_resume(dir_, kSteps);
  EXPECT_EQ(point.next_trial, 0);
  EXPECT_EQ(point.recorded_trials, 0);
  EXPECT_TRUE(point.repairs.empty());
}

TEST_F(RunRecovery, HalfRowsAndTheRowsOfAnUnrecordedTrialAreCutAndThePendingStateCommitted) {
  write_both(dir_ / "reference");
  write_both(dir_);
  state(1).save(dir_);
  state(2).save_pending(dir_);  // the logger recorded trial 1, the learner had not committed yet
  {
    std::ofstream steps(dir_ / "steps.csv", std::ios::app);
    steps << "2,0,0.25,1e-3\n2,1,0.5";  // trial 2 under way: a whole row and a half one
    std::ofstream summary(dir_ / "summary.csv", std::ios::app);
    summary << "2,0.1";  // cannot happen (rows after steps), but a half row is cut wherever it is
  }
  const mrlc::ResumePoint point = mrlc::prepare_resume(dir_, kSteps);
  EXPECT_EQ(point.next_trial, 2);
  EXPECT_EQ(point.recorded_trials, 2);
  EXPECT_EQ(point.last_recorded, 1);
  EXPECT_EQ(point.repairs.size(), 3u);
  EXPECT_EQ(read_file(dir_ / "steps.csv"), read_file(dir_ / "reference" / "steps.csv"));
  EXPECT_EQ(read_file(dir_ / "summary.csv"), read_file(dir_ / "reference" / "summary.csv"));
  EXPECT_FALSE(fs::exists(mrlc::LearnerState::pending_path_in(dir_)));
  mrlc::LearnerState committed;
  ASSERT_TRUE(committed.load(dir_));
  EXPECT_EQ(committed.next_trial, 2);
  // Agreeing files need nothing more, and pass the check that changes nothing.
  EXPECT_TRUE(mrlc::prepare_resume(dir_, kSteps).repairs.empty());
  EXPECT_EQ(mrlc::prepare_resume(dir_, kSteps, true, /*repair=*/false).next_trial, 2);
  EXPECT_TRUE(point.complete(2));
  EXPECT_FALSE(point.complete(3));
}

TEST_F(RunRecovery, APendingStateTheLoggerNeverConfirmedIsDroppedAndItsTrialRunsAgain) {
  {
    mrlc::TrialFiles files(dir_, {}, true, false);
    files.write(first_, summary_of(first_));
  }
  const std::string steps_after_first = read_file(dir_ / "steps.csv");
  {
    // The logger died between trial 1's rows and its summary row.
    std::ofstream steps(dir_ / "steps.csv", std::ios::app);
    std::string rows = read_file(dir_ / "steps.csv").substr(read_lines(dir_ / "steps.csv")[0].size() + 1);
    for (std::size_t at = 0; (at = rows.find("\n0,", at)) != std::string::npos;) rows.replace(at, 3, "\n1,");
    steps << "1" << rows.substr(1);
  }
  state(1).save(dir_);
  state(2).save_pending(dir_);
  const mrlc::ResumePoint point = mrlc::prepare_resume(dir_, kSteps);
  EXPECT_EQ(point.next_trial, 1);
  EXPECT_EQ(point.last_recorded, 0);
  EXPECT_EQ(read_file(dir_ / "steps.csv"), steps_after_first);
  EXPECT_FALSE(fs::exists(mrlc::LearnerState::pending_path_in(dir_)));
}

TEST_F(RunRecovery, NoTrialRecordedStartsAtZeroWhateverTheHalfHeader) {
  std::ofstream(dir_ / "steps.csv") << "trial,st";
  std::ofstream(dir_ / "summary.csv") << "trial,w_inf_1\n";
  const mrlc::ResumePoint point = mrlc::prepare_resume(dir_, kSteps);
  EXPECT_EQ(point.next_trial, 0);
  EXPECT_EQ(fs::file_size(dir_ / "steps.csv"), 0u);  // started afresh by the writer
}

TEST_F(RunRecovery, FilesThatCannotAgreeAreRefusedWithTheReason) {
  write_both(dir_);
  state(2).save(dir_);
  {
    // steps.csv lost trial 1's last row: the summary says more than the steps hold.
    const std::string steps = read_file(dir_ / "steps.csv");
    const std::size_t last = steps.rfind('\n', steps.size() - 2);
    std::ofstream(dir_ / "steps.csv", std::ios::trunc) << steps.substr(0, last + 1);
  }
  try {
    mrlc::prepare_resume(dir_, kSteps);
    FAIL() << "should have thrown";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ends at trial 1 step 8"), std::string::npos) << e.what();
  }
  // A learner state behind the recorded trials, and recorded trials without a learner state.
  write_both(dir_ / "behind");
  state(1).save(dir_ / "behind");
  EXPECT_THROW(mrlc::prepare_resume(dir_ / "behind", kSteps), std::runtime_error);
  write_both(dir_ / "stateless");
  EXPECT_THROW(mrlc::prepare_resume(dir_ / "stateless", kSteps), std::runtime_error);
}

TEST_F(RunRecovery, TheCheckWithoutRepairChangesNothingAndSaysWhatNeedsARepair) {
  write_both(dir_);
  state(2).save(dir_);
  std::ofstream(dir_ / "steps.csv", std::ios::app) << "2,0,1";
  const std::string before = read_file(dir_ / "steps.csv");
  try {
    mrlc::prepare_resume(dir_, kSteps, true, /*repair=*/false);
    FAIL() << "should have thrown";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("needs a repair"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(dir_ / "steps.csv"), before);
}

}  // namespace
