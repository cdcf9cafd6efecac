// The files of a run directory, shared by the in-process runner and the logger component:
//   summary.csv  one row per trial (TrialSummary, plus any extra columns a runner adds)
//   steps.csv    one row per trial and step: desired, measured, force, command, feedforward, impedance error
// Numbers are written in the shortest form that reads back to the same double (std::to_chars), so two runs
// can be compared bit for bit. Each writer flushes at the end of every trial: a crash loses at most the
// trial in flight.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "mrlc/experiment.h"

namespace mrlc {

/// Creates a fresh run directory. Refuses (std::runtime_error) a directory that already holds a run, so no
/// recorded data is ever overwritten.
void create_run_directory(const std::filesystem::path& dir);
/// runs/<UTC timestamp>, unique.
std::filesystem::path default_run_directory(const std::filesystem::path& parent = "runs");

/// A CSV file written row by row through a fixed buffer.
class CsvWriter {
 public:
  /// append: continue an existing file (resuming a run), whose header must be this one; a missing or empty
  /// file is started as usual.
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header, bool append = false);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  CsvWriter& add(double value);
  CsvWriter& add(long value);
  CsvWriter& add(int value) { return add(static_cast<long>(value)); }
  void end_row();
  void flush();

 private:
  void separator();
  std::FILE* file_ = nullptr;
  std::string row_;
  bool first_in_row_ = true;
};

/// summary.csv: trial,w_inf_1..3,e_inf_1..3,f_max,contact_first_step,contact_last_step,p_bar,
/// w_true_inf_1..3[,extra...]
class SummaryWriter {
 public:
  explicit SummaryWriter(const std::filesystem::path& path, const std::vector<std::string>& extra_columns = {},
                         bool append = false);
  void write(const TrialSummary& summary, const std::vector<double>& extra = {});

 private:
  CsvWriter csv_;
};

/// steps.csv: trial,step and, per joint i, theta_d_i, theta_dot_d_i, theta_i, theta_dot_i (measured),
/// f_i (measured), f_true_i, u_i, m_i, w_i (w_hat_2 of (52)).
class StepsWriter {
 public:
  explicit StepsWriter(const std::filesystem::path& path, bool append = false);
  /// All N steps of one trial, then a flush.
  void write(const TrialRecord& record);

 private:
  CsvWriter csv_;
};

/// Writes text to a file whole (configuration copies, analysis reports, metadata).
void write_text_file(const std::filesystem::path& path, const std::string& text);

/// learner_state.csv: the next trial and its feedforward m, saved by the learner after every trial so that a
/// learner started on the same run directory resumes there. Numbers in shortest round-trip form: the resumed
/// profile is the saved one, bit for bit. The file is replaced atomically (temporary file, then rename).
struct LearnerState {
  int next_trial = 0;
  FeedforwardProfile feedforward;

  static std::filesystem::path path_in(const std::filesystem::path& run_dir) { return run_dir / "learner_state.csv"; }
  /// Reads the state of a run directory; false when there is none. Throws std::runtime_error on a malformed file.
  bool load(const std::filesystem::path& run_dir);
  void save(const std::filesystem::path& run_dir) const;
};

/// Number of data rows of a CSV file (0 when it does not exist).
int count_csv_rows(const std::filesystem::path& path);

}  // namespace mrlc
