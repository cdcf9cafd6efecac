// The files of a run directory, shared by the in-process runner and the logger component:
//   summary.csv  one row per trial (TrialSummary, plus any extra columns a runner adds)
//   steps.csv    one row per trial and step: desired, measured, force, command, feedforward, impedance error
// Numbers are written in the shortest form that reads back to the same double (std::to_chars), so two runs
// can be compared bit for bit.
//
// Crash consistency (what survives a kill -9 of any process, a full disk, a power cut):
//   - a trial is written by TrialFiles as one transaction: its steps.csv rows reach the disk (write + fsync)
//     before its summary.csv row; a write error cuts both files back to the last whole trial;
//   - learner_state.csv (committed) and learner_state.next.csv (pending) hold m_k and m_{k+1}: the learner
//     commits m_{k+1} only once the logger has reported trial k recorded (see components/learner);
//   - prepare_resume() makes the files of an interrupted run agree (a half row, the rows of a trial without
//     its summary, a pending state the logger never confirmed) and says where the run goes on.
#pragma once

#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mrlc/trial_record.h"

namespace mrlc {

/// The steps by which a file reaches the disk, in the order a power cut needs them: the bytes written, the
/// file fsynced, then (a new name) the rename or creation, then its directory fsynced so that the name itself
/// is on disk. Every writer of this library goes through them; a test observes them (set_disk_step_observer).
enum class DiskStep { kWrite, kSyncFile, kRename, kSyncDirectory };
/// "write", "fsync", "rename", "fsync directory": for test messages.
const char* to_string(DiskStep step);
/// Called after each disk step succeeded, with the file (or directory) it concerns; nullptr: none (the default).
/// For tests: a durability bug (a missing fsync) is invisible to a crash test, whose page cache survives.
using DiskStepObserver = void (*)(DiskStep step, const std::filesystem::path& path);
void set_disk_step_observer(DiskStepObserver observer);

/// Creates a fresh run directory. Refuses (std::runtime_error) a directory that already holds a run, so no
/// recorded data is ever overwritten.
void create_run_directory(const std::filesystem::path& dir);
/// The exclusive hold of a run directory by the one process that writes it (mrlc_launch, with the roles it
/// starts, or mrlc_inprocess), for as long as the object lives: flock(2) on DIR/run.lock, which also names the
/// holder (pid, host, program, since). A second writer is refused before it changes anything. The kernel drops
/// the lock when the holder exits, however it ends (kill -9 included), so a stale run.lock is taken over
/// without harm and --resume after a crash works. Not inherited by the processes the holder starts.
class RunDirectoryLock {
 public:
  /// Takes the lock of `dir` (created if need be: the lock lives in it) for `program`. Throws RunDirectoryBusy naming
  /// the holder when another process holds it, std::runtime_error when the lock file cannot be made.
  RunDirectoryLock(const std::filesystem::path& dir, const std::string& program);
  ~RunDirectoryLock();
  RunDirectoryLock(const RunDirectoryLock&) = delete;
  RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;
  static constexpr const char* kFileName = "run.lock";

 private:
  int fd_ = -1;
};

/// Another process writes the run directory: "run directory D is in use by mrlc_launch (pid 4711 on host h,
/// since 2026-12-22T11:40:03Z); ...".
class RunDirectoryBusy : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// runs/<UTC timestamp>, unique.
std::filesystem::path default_run_directory(const std::filesystem::path& parent = "runs");

/// A CSV file written row by row into a buffer that commit() puts on disk (write, then fsync; a new file's
/// directory is fsynced once, after its header); rollback() cuts the file back to its size at the last commit. Rows are
/// never left half written by a write error.
class CsvWriter {
 public:
  /// append: continue an existing file (resuming a run), whose header must be this one; a missing or empty
  /// file is started as usual. The header is on disk when the constructor returns.
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header, bool append = false);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  CsvWriter& add(double value);
  CsvWriter& add(long value);
  CsvWriter& add(int value) { return add(static_cast<long>(value)); }
  void end_row();
  /// Writes the buffered rows and fsyncs. Throws std::runtime_error naming the file and the error (e.g. "No
  /// space left on device"); the buffered rows are then still pending: rollback() drops them.
  void commit();
  /// Drops the rows not committed and cuts the file back to its committed size.
  void rollback() { rollback_to(committed_size_); }
  /// Drops the rows not committed and cuts the file back to size bytes (a committed size of before).
  void rollback_to(long long size);
  long long committed_size() const { return committed_size_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void separator();
  std::filesystem::path path_;
  int fd_ = -1;
  long long committed_size_ = 0;
  std::string pending_;  ///< whole rows not committed yet
  std::string row_;      ///< the row being built
  bool first_in_row_ = true;
};

/// summary.csv: trial,w_inf_1..3,e_inf_1..3,f_max,contact_first_step,contact_last_step,p_bar,
/// w_true_inf_1..3[,extra...]
class SummaryWriter {
 public:
  explicit SummaryWriter(const std::filesystem::path& path, const std::vector<std::string>& extra_columns = {},
                         bool append = false);
  /// One row, committed (on disk when it returns).
  void write(const TrialSummary& summary, const std::vector<double>& extra = {});
  /// One row, buffered until commit().
  void add(const TrialSummary& summary, const std::vector<double>& extra = {});
  CsvWriter& csv() { return csv_; }

 private:
  CsvWriter csv_;
};

/// steps.csv: trial,step and, per joint i, theta_d_i, theta_dot_d_i, theta_i, theta_dot_i (measured),
/// f_i (measured), f_true_i, u_i, m_i, w_i (w_hat_2 of (52)).
class StepsWriter {
 public:
  explicit StepsWriter(const std::filesystem::path& path, bool append = false);
  /// All N steps of one trial, committed (on disk when it returns).
  void write(const TrialRecord& record);
  /// All N steps of one trial, buffered until commit().
  void add(const TrialRecord& record);
  CsvWriter& csv() { return csv_; }

 private:
  CsvWriter csv_;
};

/// summary.csv and steps.csv of a run, written a trial at a time as one transaction.
class TrialFiles {
 public:
  /// steps: false for a run without steps.csv (mrlc_inprocess --no-steps). append: continue a resumed run.
  TrialFiles(const std::filesystem::path& dir, const std::vector<std::string>& extra_summary_columns, bool steps,
             bool append);
  /// Trial record.trial: its steps.csv rows on disk, then its summary row. On a write error both files are
  /// cut back to the trials before and a std::runtime_error says which file failed, why, and that the files
  /// hold the trials before it whole (the caller says what can be done: its program's way to go on).
  void write(const TrialRecord& record, const TrialSummary& summary, const std::vector<double>& extra = {});

 private:
  SummaryWriter summary_;
  std::optional<StepsWriter> steps_;
};

/// Writes text to a file whole (configuration copies, analysis reports, metadata): into a temporary file,
/// fsync, then renamed over the path and the directory fsynced, so the file is the old text or the new one,
/// never a part, and after it returns the new one survives a power cut. Throws
/// std::runtime_error naming the file and the error (the temporary file is removed).
void write_text_file(const std::filesystem::path& path, const std::string& text);

/// learner_state.csv: the next trial and its feedforward m, the learner's committed state: a learner started
/// on the same run directory resumes there. learner_state.next.csv: the state after the trial the learner has
/// just finished, pending until the logger has recorded that trial (then renamed over learner_state.csv).
/// Numbers in shortest round-trip form: the resumed profile is the saved one, bit for bit. Files are replaced
/// atomically (write_text_file).
struct LearnerState {
  int next_trial = 0;
  FeedforwardProfile feedforward;

  static std::filesystem::path path_in(const std::filesystem::path& run_dir) { return run_dir / "learner_state.csv"; }
  static std::filesystem::path pending_path_in(const std::filesystem::path& run_dir) {
    return run_dir / "learner_state.next.csv";
  }
  /// Reads the committed state of a run directory; false when there is none. Throws std::runtime_error on a
  /// malformed file.
  bool load(const std::filesystem::path& run_dir) { return load_file(path_in(run_dir)); }
  bool load_file(const std::filesystem::path& path);
  void save(const std::filesystem::path& run_dir) const { save_file(path_in(run_dir)); }
  void save_pending(const std::filesystem::path& run_dir) const { save_file(pending_path_in(run_dir)); }
  void save_file(const std::filesystem::path& path) const;
  /// The pending state becomes the committed one (rename, then the directory fsynced); false when there is no
  /// pending state.
  static bool commit_pending(const std::filesystem::path& run_dir);
};

/// Where an interrupted run goes on, after its files were made to agree.
struct ResumePoint {
  int next_trial = 0;                ///< the first trial the resumed run runs
  int recorded_trials = 0;           ///< rows of summary.csv
  int last_recorded = -1;            ///< the trial of its last row, -1 when none
  std::vector<std::string> repairs;  ///< what was changed, one sentence each
  bool complete(int trials) const { return next_trial >= trials; }
};

/// Makes the files of an interrupted run in dir agree, and says where it goes on: a half row at the end of
/// summary.csv or steps.csv is cut; the steps.csv rows of trials after summary.csv's last are cut (a trial
/// whose summary was not written is not recorded, and runs again); a pending learner state is committed if it
/// is the state after the last recorded trial, else dropped; the committed learner state must then name a
/// trial after the last recorded one (later, if the logger gave trials up). No learner state and no trial
/// recorded: the run starts again at trial 0. repair = false: changes nothing, throws if something would have
/// to change. Throws std::runtime_error when the files cannot be made to agree (e.g. a recorded trial without
/// its steps.csv rows), naming the file and what is wrong. steps: N of the run; with_steps: the run writes
/// steps.csv.
ResumePoint prepare_resume(const std::filesystem::path& dir, int steps, bool with_steps = true, bool repair = true);

/// A resumed run keeps the file of its part before trial K (launch.yaml, metadata.yaml, run.mcap): renames
/// dir/name to dir/<stem>.until-trial-K<ext>, or, if a resume at the same trial left one already (that attempt
/// recorded no trial), to <stem>.until-trial-K.2<ext>, .3, ...: never over a file. Returns the new path.
std::filesystem::path keep_until_trial(const std::filesystem::path& dir, const std::string& name, int trial);

/// Number of data rows of a CSV file (0 when it does not exist).
int count_csv_rows(const std::filesystem::path& path);

}  // namespace mrlc
