#include "proc_state.h"

#include <cctype>
#include <fstream>
#include <iterator>

namespace mrlc::launch {

std::optional<char> parse_stat_state(const std::string& stat_line) {
  // "<pid> (<comm>) <state> <ppid> ...", comm as the process named itself (spaces and ')' allowed).
  const auto open = stat_line.find(" (");
  const auto close = stat_line.rfind(')');
  if (open == 0 || open == std::string::npos || close == std::string::npos || close < open) return std::nullopt;
  for (std::size_t i = 0; i < open; ++i)
    if (!std::isdigit(static_cast<unsigned char>(stat_line[i]))) return std::nullopt;
  if (stat_line.size() < close + 3 || stat_line[close + 1] != ' ') return std::nullopt;
  const char state = stat_line[close + 2];
  if (!std::isalpha(static_cast<unsigned char>(state))) return std::nullopt;
  if (close + 3 < stat_line.size() && !std::isspace(static_cast<unsigned char>(stat_line[close + 3])))
    return std::nullopt;
  return state;
}

bool is_stopped_state(char state) { return state == 'T' || state == 't'; }

std::optional<char> process_state(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  if (!in) return std::nullopt;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_stat_state(text);
}

}  // namespace mrlc::launch
