// The output of the roles, line by line: "[role] line" on the launcher's stdout or stderr, except stdout
// lines that start with the table marker, which are printed bare on stdout (the logger's live table).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace mrlc::launch {

/// A stdout line starting with this is printed without the marker and without the role prefix.
inline constexpr std::string_view kTableMarker = "|table| ";

enum class Stream { kOut, kErr };

/// One printed line: where it goes and its text, newline included.
using LineSink = std::function<void(Stream, const std::string&)>;

/// The text to print for one complete line (without its newline) of a role's stream.
std::string format_line(const std::string& role, Stream stream, std::string_view line);

/// Cuts one stream of one role into lines and hands each formatted line to a sink.
class LineSplitter {
 public:
  /// A line longer than max_line bytes is cut and printed in pieces.
  LineSplitter(std::string role, Stream stream, LineSink sink, std::size_t max_line = 64 * 1024);
  /// Bytes as read from the pipe.
  void feed(const char* data, std::size_t size);
  /// End of the stream: prints a partial last line, if any.
  void finish();

 private:
  void emit(std::string_view line);
  std::string role_;
  Stream stream_;
  LineSink sink_;
  std::size_t max_line_;
  std::string pending_;
};

/// The sink of mrlc_launch: writes to stdout or stderr and flushes after every line.
void print_line(Stream stream, const std::string& text);

}  // namespace mrlc::launch
