// The output of the roles, line by line: "[role] line" on the launcher's stdout or stderr, except stdout
// lines that start with the table marker, which are printed bare on stdout (the logger's live table).
// Each role's lines also go to its log file (RoleOutput, LogFile): every line there, and on the terminal only
// those of a level at or above the print level (a role's log line starts "[HH:MM:SS.mmm] [level] "), the
// table and the lines that are no log line (a crash, a library's own message).
#pragma once

#include <spdlog/common.h>

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace mrlc::launch {

/// A stdout line starting with this is printed without the marker and without the role prefix.
inline constexpr std::string_view kTableMarker = "|table| ";

enum class Stream { kOut, kErr };

/// One printed line: where it goes and its text, newline included.
using LineSink = std::function<void(Stream, const std::string&)>;
/// One complete line of a role's stream, without its newline.
using LineHandler = std::function<void(Stream, std::string_view)>;

/// The text to print for one complete line (without its newline) of a role's stream.
std::string format_line(const std::string& role, Stream stream, std::string_view line);

/// The level of a role's log line, from the prefix its logger writes, "[HH:MM:SS.mmm] [level] " (trace,
/// debug, info, warning or warn, error, critical); nullopt for any other line.
std::optional<spdlog::level::level_enum> line_level(std::string_view line);

/// Cuts one stream of one role into lines and hands each to a handler.
class LineSplitter {
 public:
  /// A line longer than max_line bytes is cut and handed on in pieces.
  LineSplitter(Stream stream, LineHandler handler, std::size_t max_line = 64 * 1024);
  /// Each line formatted (format_line) and handed to the sink.
  LineSplitter(std::string role, Stream stream, LineSink sink, std::size_t max_line = 64 * 1024);
  /// Bytes as read from the pipe.
  void feed(const char* data, std::size_t size);
  /// End of the stream: hands on a partial last line, if any.
  void finish();

 private:
  void emit(std::string_view line);
  Stream stream_;
  LineHandler handler_;
  std::size_t max_line_;
  std::string pending_;
};

/// A log file, opened for appending (created if absent, mode 0644, not inherited by the roles).
class LogFile {
 public:
  /// Throws std::runtime_error naming the file when it cannot be opened.
  explicit LogFile(std::filesystem::path path);
  ~LogFile();
  LogFile(const LogFile&) = delete;
  LogFile& operator=(const LogFile&) = delete;
  /// Appends text whole; false when it could not (error() says why; a full disk).
  bool write(std::string_view text);
  const std::filesystem::path& path() const { return path_; }
  const std::string& error() const { return error_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::string error_;
};

/// Where the lines of one role go: every line into its log file, if it has one (as on the terminal, without
/// the "[role] " prefix); to the sink, as format_line prints it, the lines that are no log line (line_level:
/// the table, a crash, a library's own output) and the log lines of print_level or above. Without a log file
/// (none opened, or it could not be opened or written: a warning says so) every line goes to the sink.
class RoleOutput {
 public:
  RoleOutput(std::string role, LineSink sink, spdlog::level::level_enum print_level = spdlog::level::trace);
  /// From now on every line also goes to this file, appended.
  void open_file(const std::filesystem::path& path);
  void line(Stream stream, std::string_view line);

 private:
  void drop_file(const std::string& why);
  std::string role_;
  LineSink sink_;
  spdlog::level::level_enum print_level_;
  std::unique_ptr<LogFile> file_;
};

/// The sink of mrlc_launch: writes to stdout or stderr and flushes after every line.
void print_line(Stream stream, const std::string& text);

}  // namespace mrlc::launch
