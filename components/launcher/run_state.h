// The state of a launch: each role's process and how it ended, and the outcome of the run. The supervisor
// keeps it up to date; record.h writes it to <run dir>/launch.yaml.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "plan.h"

namespace mrlc::launch {

using WallTime = std::chrono::system_clock::time_point;
using SteadyTime = std::chrono::steady_clock::time_point;

struct RoleRun {
  RolePlan plan;
  pid_t pid = -1;
  bool started = false;  ///< forked
  bool running = false;  ///< not reaped yet
  WallTime start_time{}, end_time{};
  SteadyTime start_steady{}, end_steady{};
  std::optional<int> exit_status;           ///< when it exited
  std::optional<int> signal;                ///< when a signal killed it
  std::optional<long> peak_rss_kb;          ///< its largest resident set (getrusage ru_maxrss) [KiB]
  bool term_sent = false;                   ///< the launcher sent it SIGTERM
  bool kill_sent = false;                   ///< the launcher sent it SIGKILL
  bool stopped_by_launcher = false;         ///< it ended after the launcher signalled it
  std::string start_error;                  ///< fork or exec failure
  std::vector<std::string> shm_segments;    ///< Fast DDS segments it was seen holding (shm.h), sorted
  std::optional<SteadyTime> stopped_since;  ///< seen stopped (SIGSTOP, a debugger) since then, not yet resumed
};

enum class Outcome { kRunning, kComplete, kInterrupted, kFailed };

struct RunState {
  Outcome outcome = Outcome::kRunning;
  std::string reason;
  std::optional<int> exit_status;  ///< the launcher's, once known
  std::optional<WallTime> ended;
  std::vector<std::string> problems;  ///< what made a complete or interrupted run exit 1
};

/// Facts of the launch itself, for the record.
struct LaunchInfo {
  std::string version;
  std::string deployment;  ///< absolute path of the deployment file
  std::vector<std::string> command_line;
  std::string working_directory;
  std::string run_directory;
  std::string discovery;  ///< "multicast", or "server IPv4:port"
  std::string transport;  ///< "builtin" or "udp"
  std::string network;    ///< "host" or "lan"
  std::string security;   ///< "none", or "keystore DIR"
  WallTime started{};
  double stop_timeout_s = 2.0;
};

/// UTC ISO 8601 with milliseconds: 2026-12-12T08:15:00.123Z.
std::string iso_utc(WallTime time);
/// "complete", "interrupted", "failed" (or "running").
const char* outcome_name(Outcome outcome);
/// "SIGKILL", or "SIG<n>" for a signal without a name.
std::string signal_name(int signal);
/// "exit status 3", "killed by signal 9 (SIGKILL)", "running", "not started".
std::string status_text(const RoleRun& role);
/// An ended role stopped cleanly: exit status 0, or killed by a SIGTERM of the launcher (or, during an
/// interrupted run, by the SIGINT of a terminal Ctrl-C).
bool ended_cleanly(const RoleRun& role, Outcome outcome);

}  // namespace mrlc::launch
