#include "mrlc/run_files.h"

#include <atomic>
#include <charconv>
#include <chrono>
#include <ctime>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <cerrno>

#include "mrlc/learning.h"  // impedance_error_2

namespace mrlc {

namespace fs = std::filesystem;

namespace {
std::atomic<DiskStepObserver> disk_step_observer{nullptr};
}  // namespace

const char* to_string(DiskStep step) {
  switch (step) {
    case DiskStep::kWrite:
      return "write";
    case DiskStep::kSyncFile:
      return "fsync";
    case DiskStep::kRename:
      return "rename";
    case DiskStep::kSyncDirectory:
      return "fsync directory";
  }
  return "?";
}

void set_disk_step_observer(DiskStepObserver observer) { disk_step_observer.store(observer); }

fs::path default_run_directory(const fs::path& parent) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  fs::path dir = parent / stamp;
  for (int n = 2; fs::exists(dir); ++n) dir = parent / (std::string(stamp) + "-" + std::to_string(n));
  return dir;
}

namespace {

std::string system_error_text(int error) { return std::error_code(error, std::generic_category()).message(); }

void observed(DiskStep step, const fs::path& path) {
  if (const DiskStepObserver observer = disk_step_observer.load()) observer(step, path);
}

/// Writes all of data at offset, retrying short writes; throws naming the file.
void write_all(int fd, const std::string& data, long long offset, const fs::path& path) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::pwrite(fd, data.data() + done, data.size() - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error("cannot write " + path.string() + ": " + system_error_text(errno));
    if (n == 0) throw std::runtime_error("cannot write " + path.string() + ": no progress");
    done += static_cast<std::size_t>(n);
  }
  observed(DiskStep::kWrite, path);
}

void sync(int fd, const fs::path& path) {
  if (::fsync(fd) != 0) throw std::runtime_error("cannot write " + path.string() + ": " + system_error_text(errno));
  observed(DiskStep::kSyncFile, path);
}

/// A name created or renamed in `dir` is on disk only once the directory itself is fsynced.
void sync_directory(const fs::path& dir) {
  const fs::path name = dir.empty() ? fs::path(".") : dir;
  const int fd = ::open(name.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int error = errno;
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot sync directory " + name.string() + ": " + system_error_text(error));
  }
  ::close(fd);
  observed(DiskStep::kSyncDirectory, name);
}

void rename_durably(const fs::path& from, const fs::path& to) {
  if (::rename(from.c_str(), to.c_str()) != 0)
    throw std::runtime_error("cannot rename " + from.string() + " to " + to.string() + ": " + system_error_text(errno));
  observed(DiskStep::kRename, to);
  sync_directory(to.parent_path());
}

}  // namespace

void create_run_directory(const fs::path& dir) {
  if (fs::exists(dir / "summary.csv") || fs::exists(dir / "steps.csv"))
    throw std::runtime_error("run directory " + dir.string() + " already holds a run; choose another --out");
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw std::runtime_error("cannot create run directory " + dir.string() + ": " + error.message());
  // Writable? Checked now, before anything runs, by writing (a read-only mount refuses even root).
  const fs::path probe = dir / ".mrlc-write-probe";
  {
    std::ofstream out(probe);
    out << "x";
    out.flush();
    if (!out) throw std::runtime_error("cannot write into run directory " + dir.string() + "; choose another --out");
  }
  fs::remove(probe, error);
  sync_directory(dir.parent_path());  // the run directory's own name
}

namespace {

std::string utc_now_iso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return stamp;
}

/// "mrlc_launch (pid 4711 on host lab1, since ...)" from a lock file's `key: value` lines.
std::string describe_holder(int fd) {
  std::string text(512, '\0');
  const ssize_t n = ::pread(fd, text.data(), text.size(), 0);
  text.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  auto value = [&text](const std::string& key) {
    const auto at = text.find(key + ": ");
    if (at == std::string::npos) return std::string("?");
    const auto start = at + key.size() + 2;
    return text.substr(start, text.find('\n', start) - start);
  };
  if (text.empty()) return "another process (it has not written its name yet)";
  return value("program") + " (pid " + value("pid") + " on host " + value("host") + ", since " + value("since") + ")";
}

}  // namespace

RunDirectoryLock::RunDirectoryLock(const fs::path& dir, const std::string& program) {
  std::error_code created;
  fs::create_directories(dir, created);
  if (created) throw std::runtime_error("cannot create run directory " + dir.string() + ": " + created.message());
  const fs::path path = dir / kFileName;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error("cannot write into run directory " + dir.string() + " (its lock file " + kFileName + ": " +
                             system_error_text(errno) + "); choose another --out");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    const std::string holder = error == EWOULDBLOCK ? describe_holder(fd_) : std::string();
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK)
      throw std::runtime_error("cannot lock " + path.string() + ": " + system_error_text(error));
    throw RunDirectoryBusy("run directory " + dir.string() + " is in use by " + holder +
                           ": one run writes a directory at a time; wait for it to end, or choose another --out");
  }
  char host[256] = "?";
  ::gethostname(host, sizeof host - 1);
  const std::string text = "program: " + program + "\npid: " + std::to_string(::getpid()) + "\nhost: " + host +
                           "\nsince: " + utc_now_iso8601() + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, text.data(), text.size(), 0) < 0) {
    // Who holds it is only for the next one's message: the lock itself is the flock, held all the same.
  }
}

RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

CsvWriter::CsvWriter(const fs::path& path, const std::vector<std::string>& header, bool append) : path_(path) {
  row_.reserve(4096);
  for (const auto& name : header) {
    separator();
    row_ += name;
  }
  const bool continuing = append && fs::exists(path) && fs::file_size(path) > 0;
  if (continuing) {
    std::ifstream in(path);
    std::string first;
    std::getline(in, first);
    if (first != row_) throw std::runtime_error(path.string() + ": cannot append, its header is not " + row_);
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (continuing ? 0 : O_TRUNC), 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open " + path.string() + " for writing: " + system_error_text(errno));
  if (continuing) {
    committed_size_ = static_cast<long long>(fs::file_size(path));
    row_.clear();
    first_in_row_ = true;
  } else {
    end_row();
    commit();
    sync_directory(path.parent_path());  // the new file's name
  }
}

CsvWriter::~CsvWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void CsvWriter::separator() {
  if (!first_in_row_) row_ += ',';
  first_in_row_ = false;
}

CsvWriter& CsvWriter::add(double value) {
  separator();
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  row_.append(buffer, result.ptr);
  return *this;
}

CsvWriter& CsvWriter::add(long value) {
  separator();
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  row_.append(buffer, result.ptr);
  return *this;
}

void CsvWriter::end_row() {
  row_ += '\n';
  pending_ += row_;
  row_.clear();
  first_in_row_ = true;
}

void CsvWriter::commit() {
  if (pending_.empty()) return;
  write_all(fd_, pending_, committed_size_, path_);
  sync(fd_, path_);
  committed_size_ += static_cast<long long>(pending_.size());
  pending_.clear();
}

void CsvWriter::rollback_to(long long size) {
  pending_.clear();
  row_.clear();
  first_in_row_ = true;
  if (::ftruncate(fd_, static_cast<off_t>(size)) != 0)
    throw std::runtime_error("cannot cut " + path_.string() +
                             " back to its last whole row: " + system_error_text(errno));
  committed_size_ = size;
}

namespace {

std::vector<std::string> summary_header(const std::vector<std::string>& extra) {
  std::vector<std::string> header = {"trial",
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
  header.insert(header.end(), extra.begin(), extra.end());
  return header;
}

std::vector<std::string> steps_header() {
  std::vector<std::string> header = {"trial", "step"};
  for (const char* name : {"theta_d", "theta_dot_d", "theta", "theta_dot", "f", "f_true", "u", "m", "w"})
    for (int i = 1; i <= kJoints; ++i) header.push_back(std::string(name) + "_" + std::to_string(i));
  return header;
}

}  // namespace

SummaryWriter::SummaryWriter(const fs::path& path, const std::vector<std::string>& extra_columns, bool append)
    : csv_(path, summary_header(extra_columns), append) {}

void SummaryWriter::add(const TrialSummary& s, const std::vector<double>& extra) {
  csv_.add(s.trial);
  for (int i = 0; i < kJoints; ++i) csv_.add(s.w_inf[i]);
  for (int i = 0; i < kJoints; ++i) csv_.add(s.e_inf[i]);
  csv_.add(s.f_max).add(s.contact_first_step).add(s.contact_last_step).add(s.p_bar);
  for (int i = 0; i < kJoints; ++i) csv_.add(s.w_true_inf[i]);
  for (double value : extra) csv_.add(value);
  csv_.end_row();
}

void SummaryWriter::write(const TrialSummary& s, const std::vector<double>& extra) {
  add(s, extra);
  csv_.commit();
}

StepsWriter::StepsWriter(const fs::path& path, bool append) : csv_(path, steps_header(), append) {}

void StepsWriter::write(const TrialRecord& r) {
  add(r);
  csv_.commit();
}

void StepsWriter::add(const TrialRecord& r) {
  for (int j = 0; j < r.steps(); ++j) {
    const auto s = static_cast<std::size_t>(j);
    csv_.add(r.trial).add(j);
    const Vec3 w = impedance_error_2(r.impedance_error[s]);
    for (const Vec3& v :
         {Vec3(position(r.desired[s])), Vec3(velocity(r.desired[s])), Vec3(position(r.measured[s])),
          Vec3(velocity(r.measured[s])), r.force_measured[s], r.force_true[s], r.command[s], r.feedforward[s], w})
      for (int i = 0; i < kJoints; ++i) csv_.add(v[i]);
    csv_.end_row();
  }
}

TrialFiles::TrialFiles(const fs::path& dir, const std::vector<std::string>& extra_summary_columns, bool steps,
                       bool append)
    : summary_(dir / "summary.csv", extra_summary_columns, append) {
  if (steps) steps_.emplace(dir / "steps.csv", append);
}

void TrialFiles::write(const TrialRecord& record, const TrialSummary& summary, const std::vector<double>& extra) {
  const long long steps_before = steps_ ? steps_->csv().committed_size() : 0;
  CsvWriter* failed = nullptr;
  try {
    if (steps_) {
      failed = &steps_->csv();
      steps_->add(record);
      steps_->csv().commit();  // the rows on disk before the summary that says the trial is there
    }
    failed = &summary_.csv();
    summary_.add(summary, extra);
    summary_.csv().commit();
  } catch (const std::exception& e) {
    std::string cut;
    try {
      summary_.csv().rollback();
      if (steps_) steps_->csv().rollback_to(steps_before);
    } catch (const std::exception& again) {
      cut = std::string("; ") + again.what() + " (a resume cuts it)";
    }
    throw std::runtime_error("trial " + std::to_string(record.trial) + " not recorded: " + e.what() + cut + "; " +
                             failed->path().parent_path().string() + " holds the trials before it, whole");
  }
}

void write_text_file(const fs::path& path, const std::string& text) {
  const fs::path temporary = path.string() + ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + path.string() + ": " + system_error_text(errno));
  try {
    write_all(fd, text, 0, path);
    sync(fd, path);
  } catch (...) {
    ::close(fd);
    ::unlink(temporary.c_str());
    throw;
  }
  if (::close(fd) != 0 || ::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error("cannot write " + path.string() + ": " + system_error_text(error));
  }
  observed(DiskStep::kRename, path);
  sync_directory(path.parent_path());
}

bool LearnerState::load_file(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  if (!std::getline(in, line) || line.rfind("next_trial,", 0) != 0)
    throw std::runtime_error(path.string() + ":1: expected next_trial,<k>");
  const auto parsed = std::from_chars(line.data() + 11, line.data() + line.size(), next_trial);
  if (parsed.ec != std::errc() || next_trial < 0) throw std::runtime_error(path.string() + ":1: bad trial number");
  std::getline(in, line);  // m_1,m_2,m_3
  feedforward.clear();
  for (int number = 3; std::getline(in, line); ++number) {
    Vec3 v;
    const char* p = line.data();
    const char* end = line.data() + line.size();
    for (int i = 0; i < kJoints; ++i) {
      const auto r = std::from_chars(p, end, v[i]);
      if (r.ec != std::errc())
        throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": malformed row");
      p = r.ptr + (r.ptr < end ? 1 : 0);
    }
    feedforward.push_back(v);
  }
  return true;
}

void LearnerState::save_file(const fs::path& path) const {
  std::string text = "next_trial," + std::to_string(next_trial) + "\nm_1,m_2,m_3\n";
  char buffer[32];
  for (const Vec3& v : feedforward)
    for (int i = 0; i < kJoints; ++i) {
      const auto r = std::to_chars(buffer, buffer + sizeof buffer, v[i]);
      text.append(buffer, r.ptr);
      text += i + 1 < kJoints ? ',' : '\n';
    }
  write_text_file(path, text);
}

bool LearnerState::commit_pending(const fs::path& run_dir) {
  if (::rename(pending_path_in(run_dir).c_str(), path_in(run_dir).c_str()) != 0) {
    if (errno == ENOENT) return false;
    throw std::runtime_error("cannot commit " + pending_path_in(run_dir).string() + ": " + system_error_text(errno));
  }
  observed(DiskStep::kRename, path_in(run_dir));
  sync_directory(run_dir);
  return true;
}

fs::path keep_until_trial(const fs::path& dir, const std::string& name, int trial) {
  const fs::path from = dir / name;
  const std::string until = from.stem().string() + ".until-trial-" + std::to_string(trial);
  const std::string ext = from.extension().string();
  fs::path to = dir / (until + ext);
  for (int n = 2; fs::exists(to); ++n) to = dir / (until + "." + std::to_string(n) + ext);
  rename_durably(from, to);
  return to;
}

int count_csv_rows(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return 0;
  int lines = 0;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) ++lines;
  return lines > 0 ? lines - 1 : 0;
}

namespace {

/// The trial and step of a steps.csv or summary.csv row ("trial,step,..." / "trial,..."); false if malformed.
bool leading_numbers(std::string_view line, long& first, long& second) {
  const char* p = line.data();
  const char* end = p + line.size();
  auto r = std::from_chars(p, end, first);
  if (r.ec != std::errc() || r.ptr == end || *r.ptr != ',') return false;
  r = std::from_chars(r.ptr + 1, end, second);
  return r.ec == std::errc();
}

void cut_file(const fs::path& path, std::uintmax_t size) {
  std::error_code error;
  fs::resize_file(path, size, error);
  if (error) throw std::runtime_error("cannot cut " + path.string() + ": " + error.message());
}

/// The bytes of the file from offset to its end.
std::string read_from(const fs::path& path, std::uintmax_t offset) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

struct Change {
  bool repair;
  ResumePoint& point;
  void operator()(const std::string& what) {
    if (!repair) throw std::runtime_error("the run directory needs a repair before it can be resumed: " + what);
    point.repairs.push_back(what);
  }
};

}  // namespace

ResumePoint prepare_resume(const fs::path& dir, int steps, bool with_steps, bool repair) {
  ResumePoint point;
  Change change{repair, point};

  // summary.csv: whole rows only; its last row is the last trial recorded.
  const fs::path summary = dir / "summary.csv";
  if (fs::exists(summary)) {
    const std::string text = read_from(summary, 0);
    const std::size_t whole = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
    if (whole < text.size()) {
      change("summary.csv: cut a half-written row (" + std::to_string(text.size() - whole) + " bytes)");
      if (repair) cut_file(summary, whole);
    }
    std::size_t line_start = text.find('\n');
    for (std::size_t begin = line_start == std::string::npos ? whole : line_start + 1; begin < whole;) {
      const std::size_t stop = text.find('\n', begin);
      long trial = 0, unused = 0;
      if (!leading_numbers(std::string_view(text).substr(begin, stop - begin), trial, unused))
        throw std::runtime_error(summary.string() + ": malformed row " + std::to_string(point.recorded_trials + 1));
      point.last_recorded = static_cast<int>(trial);
      ++point.recorded_trials;
      begin = stop + 1;
    }
  }

  // steps.csv: its rows end with step N - 1 of the last recorded trial; later rows belong to a trial whose
  // summary was never written (it runs again). Read from the end, a block at a time: the file can be large.
  const fs::path steps_path = dir / "steps.csv";
  if (with_steps && fs::exists(steps_path)) {
    const std::uintmax_t size = fs::file_size(steps_path);
    std::uintmax_t block = 1 << 20;
    for (;;) {
      const std::uintmax_t from = size > block ? size - block : 0;
      const std::string tail = read_from(steps_path, from);
      // Walk back over the lines of the tail, from the last whole one.
      std::size_t end = tail.rfind('\n');
      std::uintmax_t keep = from + (end == std::string::npos ? 0 : end + 1);  // bytes of whole lines
      bool settled = end == std::string::npos && from == 0;  // no whole line at all: a half header at most
      long trial = -1, step = -1;
      while (end != std::string::npos) {
        const std::size_t prev = end == 0 ? std::string::npos : tail.rfind('\n', end - 1);
        if (prev == std::string::npos && from > 0) break;  // the line may start before the tail: read more
        const std::size_t begin = prev == std::string::npos ? 0 : prev + 1;
        const std::string_view line = std::string_view(tail).substr(begin, end - begin);
        if (prev == std::string::npos || !leading_numbers(line, trial, step)) {
          // The header (the first line), or a line that is not a row.
          if (prev != std::string::npos)
            throw std::runtime_error(steps_path.string() + ": malformed row near byte " + std::to_string(from + begin));
          trial = step = -1;
          settled = true;
          break;
        }
        if (trial <= point.last_recorded) {
          settled = true;
          break;
        }
        keep = from + begin;
        end = prev;
      }
      if (!settled) {
        block *= 4;
        continue;
      }
      if (keep < size) {
        change("steps.csv: cut " + std::to_string(size - keep) + " bytes after trial " +
               std::to_string(point.last_recorded) + " (a half row, or rows of a trial whose summary was not written)");
        if (repair) cut_file(steps_path, keep);
      }
      if (point.last_recorded >= 0 && (trial != point.last_recorded || step != steps - 1))
        throw std::runtime_error(steps_path.string() + " ends at trial " + std::to_string(trial) + " step " +
                                 std::to_string(step) + ", but summary.csv records trial " +
                                 std::to_string(point.last_recorded) + " of " + std::to_string(steps) +
                                 " steps: the files do not agree");
      break;
    }
  } else if (with_steps && point.recorded_trials > 0) {
    throw std::runtime_error(steps_path.string() + " is missing, but summary.csv records " +
                             std::to_string(point.recorded_trials) + " trials");
  }

  // The learner's state: the pending one (after trial p - 1) is committed if the logger recorded trial p - 1.
  const int after_recorded = point.last_recorded + 1;
  LearnerState pending, committed;
  if (pending.load_file(LearnerState::pending_path_in(dir))) {
    if (pending.next_trial == after_recorded) {
      change("learner_state.next.csv committed: the logger had recorded trial " + std::to_string(point.last_recorded));
      if (repair) LearnerState::commit_pending(dir);
    } else {
      change("learner_state.next.csv dropped: trial " + std::to_string(pending.next_trial - 1) + " was not recorded");
      if (repair) fs::remove(LearnerState::pending_path_in(dir));
    }
  }
  if (committed.load(dir)) {  // (without repair, a pending state has thrown above)
    if (committed.next_trial < after_recorded)
      throw std::runtime_error(LearnerState::path_in(dir).string() + " says trial " +
                               std::to_string(committed.next_trial) + " is next, but summary.csv records trial " +
                               std::to_string(point.last_recorded) + ": the files do not agree");
    if (static_cast<int>(committed.feedforward.size()) != steps)
      throw std::runtime_error(LearnerState::path_in(dir).string() + ": holds " +
                               std::to_string(committed.feedforward.size()) + " steps, the run has " +
                               std::to_string(steps));
    point.next_trial = committed.next_trial;
  } else if (point.recorded_trials > 0) {
    throw std::runtime_error("summary.csv records " + std::to_string(point.recorded_trials) +
                             " trials, but there is no " + LearnerState::path_in(dir).string());
  }
  for (const char* leftover : {"learner_state.csv.tmp", "learner_state.next.csv.tmp"})
    if (fs::exists(dir / leftover)) {
      change(std::string(leftover) + " removed (a write the learner did not finish)");
      if (repair) fs::remove(dir / leftover);
    }
  return point;
}

}  // namespace mrlc
