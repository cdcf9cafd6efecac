// A child's scheduling state, from /proc/<pid>/stat: the supervisor tells a stopped role (SIGSTOP, SIGTSTP,
// a debugger) from a running one.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>

namespace mrlc::launch {

/// The state letter of a /proc/<pid>/stat line ("R", "S", "D", "T", "t", "Z", ...): the field after the
/// command name, which is in parentheses and may itself hold spaces and ')' (so: after the last ')').
/// nullopt when the text is not such a line.
std::optional<char> parse_stat_state(const std::string& stat_line);

/// Stopped: T (by a signal: SIGSTOP, SIGTSTP, ...) or t (held at a debugger's trace stop).
bool is_stopped_state(char state);

/// The state of process pid, from /proc/<pid>/stat; nullopt when that cannot be read (no such process).
std::optional<char> process_state(pid_t pid);

}  // namespace mrlc::launch
