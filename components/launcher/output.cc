#include "output.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace mrlc::launch {

namespace {

std::string_view without_cr(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // CRLF: from a pseudo-terminal (ssh -tt)
  return line;
}

bool is_table_line(Stream stream, std::string_view line) {
  return stream == Stream::kOut && line.substr(0, kTableMarker.size()) == kTableMarker;
}

}  // namespace

std::string format_line(const std::string& role, Stream stream, std::string_view line) {
  line = without_cr(line);
  if (is_table_line(stream, line)) {
    line.remove_prefix(kTableMarker.size());
    return std::string(line) + "\n";
  }
  std::string text;
  text.reserve(role.size() + line.size() + 4);
  text += '[';
  text += role;
  text += "] ";
  text += line;
  text += '\n';
  return text;
}

std::optional<spdlog::level::level_enum> line_level(std::string_view line) {
  static constexpr std::string_view kShape = "[00:00:00.000] [";  // 0: a digit
  if (line.size() < kShape.size()) return std::nullopt;
  for (std::size_t i = 0; i < kShape.size(); ++i) {
    const char c = line[i];
    if (kShape[i] == '0' ? !(c >= '0' && c <= '9') : c != kShape[i]) return std::nullopt;
  }
  line.remove_prefix(kShape.size());
  const std::size_t close = line.find(']');
  if (close == std::string_view::npos) return std::nullopt;
  const std::string_view name = line.substr(0, close);
  static constexpr std::array<std::pair<std::string_view, spdlog::level::level_enum>, 7> kNames = {{
      {"trace", spdlog::level::trace},
      {"debug", spdlog::level::debug},
      {"info", spdlog::level::info},
      {"warning", spdlog::level::warn},
      {"warn", spdlog::level::warn},
      {"error", spdlog::level::err},
      {"critical", spdlog::level::critical},
  }};
  for (const auto& [text, level] : kNames)
    if (name == text) return level;
  return std::nullopt;
}

LineSplitter::LineSplitter(Stream stream, LineHandler handler, std::size_t max_line)
    : stream_(stream), handler_(std::move(handler)), max_line_(max_line == 0 ? 1 : max_line) {}

LineSplitter::LineSplitter(std::string role, Stream stream, LineSink sink, std::size_t max_line)
    : LineSplitter(
          stream,
          [role = std::move(role), sink = std::move(sink)](Stream s, std::string_view line) {
            sink(s, format_line(role, s, line));
          },
          max_line) {}

void LineSplitter::feed(const char* data, std::size_t size) {
  pending_.append(data, size);
  std::size_t begin = 0;
  for (;;) {
    const std::size_t newline = pending_.find('\n', begin);
    if (newline == std::string::npos) break;
    emit(std::string_view(pending_).substr(begin, newline - begin));
    begin = newline + 1;
  }
  pending_.erase(0, begin);
  if (pending_.size() > max_line_) {  // no newline in sight: hand on what there is, in whole pieces
    const std::size_t whole = pending_.size() / max_line_ * max_line_;
    emit(std::string_view(pending_).substr(0, whole));
    pending_.erase(0, whole);
  }
}

void LineSplitter::finish() {
  if (!pending_.empty()) emit(pending_);
  pending_.clear();
}

void LineSplitter::emit(std::string_view line) {
  while (line.size() > max_line_) {
    handler_(stream_, line.substr(0, max_line_));
    line.remove_prefix(max_line_);
  }
  handler_(stream_, line);
}

LogFile::LogFile(std::filesystem::path path) : path_(std::move(path)) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open " + path_.string() + ": " + std::strerror(errno));
}

LogFile::~LogFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool LogFile::write(std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = ::write(fd_, text.data(), text.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error_ = n < 0 ? std::strerror(errno) : "no progress";
      return false;
    }
    text.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

RoleOutput::RoleOutput(std::string role, LineSink sink, spdlog::level::level_enum print_level)
    : role_(std::move(role)), sink_(std::move(sink)), print_level_(print_level) {}

void RoleOutput::open_file(const std::filesystem::path& path) {
  try {
    file_ = std::make_unique<LogFile>(path);
  } catch (const std::exception& e) {
    drop_file(e.what());
  }
}

void RoleOutput::drop_file(const std::string& why) {
  file_.reset();
  spdlog::warn("{}: every line of role {} is printed here from now on", why, role_);
  print_level_ = spdlog::level::trace;
}

void RoleOutput::line(Stream stream, std::string_view line) {
  line = without_cr(line);
  const std::optional<spdlog::level::level_enum> level = line_level(line);
  bool printed = false;
  if (!file_ || !level || *level >= print_level_) {
    sink_(stream, format_line(role_, stream, line));
    printed = true;
  }
  if (!file_) return;
  std::string text(is_table_line(stream, line) ? line.substr(kTableMarker.size()) : line);
  text += '\n';
  if (file_->write(text)) return;
  drop_file("cannot write " + file_->path().string() + ": " + file_->error());
  if (!printed) sink_(stream, format_line(role_, stream, line));
}

void print_line(Stream stream, const std::string& text) {
  std::FILE* file = stream == Stream::kOut ? stdout : stderr;
  std::fwrite(text.data(), 1, text.size(), file);
  std::fflush(file);
}

}  // namespace mrlc::launch
