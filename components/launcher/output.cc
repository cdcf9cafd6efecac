#include "output.h"

#include <cstdio>
#include <utility>

namespace mrlc::launch {

std::string format_line(const std::string& role, Stream stream, std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // CRLF: from a pseudo-terminal (ssh -tt)
  if (stream == Stream::kOut && line.substr(0, kTableMarker.size()) == kTableMarker) {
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

LineSplitter::LineSplitter(std::string role, Stream stream, LineSink sink, std::size_t max_line)
    : role_(std::move(role)), stream_(stream), sink_(std::move(sink)), max_line_(max_line == 0 ? 1 : max_line) {}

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
  if (pending_.size() > max_line_) {  // no newline in sight: print what there is, in whole pieces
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
    sink_(stream_, format_line(role_, stream_, line.substr(0, max_line_)));
    line.remove_prefix(max_line_);
  }
  sink_(stream_, format_line(role_, stream_, line));
}

void print_line(Stream stream, const std::string& text) {
  std::FILE* file = stream == Stream::kOut ? stdout : stderr;
  std::fwrite(text.data(), 1, text.size(), file);
  std::fflush(file);
}

}  // namespace mrlc::launch
