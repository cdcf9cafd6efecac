#include "mrlc/run_files.h"

#include <charconv>
#include <chrono>
#include <ctime>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace mrlc {

namespace fs = std::filesystem;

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
}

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

CsvWriter::CsvWriter(const fs::path& path, const std::vector<std::string>& header, bool append) {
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
    if (first != row_)
      throw std::runtime_error(path.string() + ": cannot append, its header is not " + row_);
  }
  file_ = std::fopen(path.c_str(), continuing ? "a" : "w");
  if (!file_) throw std::runtime_error("cannot open " + path.string() + " for writing");
  if (continuing) {
    row_.clear();
    first_in_row_ = true;
  } else {
    end_row();
  }
}

CsvWriter::~CsvWriter() {
  if (file_) std::fclose(file_);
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
  std::fwrite(row_.data(), 1, row_.size(), file_);
  row_.clear();
  first_in_row_ = true;
}

void CsvWriter::flush() {
  if (std::fflush(file_) != 0) throw std::runtime_error("write failed (disk full?)");
}

namespace {

std::vector<std::string> summary_header(const std::vector<std::string>& extra) {
  std::vector<std::string> header = {"trial",   "w_inf_1", "w_inf_2", "w_inf_3",           "e_inf_1",
                                     "e_inf_2", "e_inf_3", "f_max",   "contact_first_step", "contact_last_step",
                                     "p_bar",   "w_true_inf_1", "w_true_inf_2", "w_true_inf_3"};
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

void SummaryWriter::write(const TrialSummary& s, const std::vector<double>& extra) {
  csv_.add(s.trial);
  for (int i = 0; i < kJoints; ++i) csv_.add(s.w_inf[i]);
  for (int i = 0; i < kJoints; ++i) csv_.add(s.e_inf[i]);
  csv_.add(s.f_max).add(s.contact_first_step).add(s.contact_last_step).add(s.p_bar);
  for (int i = 0; i < kJoints; ++i) csv_.add(s.w_true_inf[i]);
  for (double value : extra) csv_.add(value);
  csv_.end_row();
  csv_.flush();
}

StepsWriter::StepsWriter(const fs::path& path, bool append) : csv_(path, steps_header(), append) {}

void StepsWriter::write(const TrialRecord& r) {
  for (int j = 0; j < r.steps(); ++j) {
    const auto s = static_cast<std::size_t>(j);
    csv_.add(r.trial).add(j);
    const Vec3 w = impedance_error_2(r.impedance_error[s]);
    for (const Vec3& v : {Vec3(position(r.desired[s])), Vec3(velocity(r.desired[s])), Vec3(position(r.measured[s])),
                          Vec3(velocity(r.measured[s])), r.force_measured[s], r.force_true[s], r.command[s],
                          r.feedforward[s], w})
      for (int i = 0; i < kJoints; ++i) csv_.add(v[i]);
    csv_.end_row();
  }
  csv_.flush();
}

void write_text_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

bool LearnerState::load(const fs::path& run_dir) {
  const fs::path path = path_in(run_dir);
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
      if (r.ec != std::errc()) throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": malformed row");
      p = r.ptr + (r.ptr < end ? 1 : 0);
    }
    feedforward.push_back(v);
  }
  return true;
}

void LearnerState::save(const fs::path& run_dir) const {
  const fs::path path = path_in(run_dir), temporary = path.string() + ".tmp";
  std::string text = "next_trial," + std::to_string(next_trial) + "\nm_1,m_2,m_3\n";
  char buffer[32];
  for (const Vec3& v : feedforward)
    for (int i = 0; i < kJoints; ++i) {
      const auto r = std::to_chars(buffer, buffer + sizeof buffer, v[i]);
      text.append(buffer, r.ptr);
      text += i + 1 < kJoints ? ',' : '\n';
    }
  write_text_file(temporary, text);
  fs::rename(temporary, path);
}

int count_csv_rows(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return 0;
  int lines = 0;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) ++lines;
  return lines > 0 ? lines - 1 : 0;
}

}  // namespace mrlc
