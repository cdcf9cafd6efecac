// Starts the roles of a deployment and supervises them until the run is complete, fails or is interrupted.
//
// - The roles start in deployment order, each on two pipes (stdout, stderr) read by poll() in this thread;
//   every line is printed as "[role] line" (see output.h). With a log directory, each role's lines also go to
//   <log directory>/<role>.log, and only the table, the lines that are no log line and the log lines of
//   print_level or above are printed (RoleOutput).
// - Complete: every finishes_run role has exited 0. Failed: a required role ended before that (any status,
//   or a signal), or a finishes_run role exited non-zero. Interrupted: SIGINT, SIGTERM or SIGHUP. A role
//   that is neither required nor finishes_run may end without stopping the run (a warning).
// - Stopping: SIGTERM to every remaining role, SIGKILL to those still running stop_timeout_s later; a
//   second signal while stopping sends SIGKILL at once.
// - Exit status: 1 when the run failed, or when any role did not end cleanly (ended_cleanly()), else 0.
// - Shared memory (shm.h): every watch_interval (startup_watch_interval in a role's first startup_watch_period,
//   when its participant is made), the Fast DDS segments each running role holds are recorded;
//   when a role ended by a signal (a crash, or the launcher's SIGKILL after the stop timeout), those of its
//   segments that no live process holds are removed, in one log line. Nothing else in /dev/shm is touched.
// - Paused roles: at the same pace, each running role's state in /proc/<pid>/stat; a role seen stopped (T or t:
//   SIGSTOP, SIGTSTP, a debugger) is logged once, "role X (pid P) is stopped", and again when it runs, "role X
//   resumed after N s" (warnings). The launcher does not treat it as a failure.
#pragma once

#include <sys/types.h>

#include <spdlog/common.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "output.h"
#include "plan.h"
#include "process.h"
#include "run_state.h"
#include "shm.h"

namespace mrlc::launch {

struct SupervisorOptions {
  double stop_timeout_s = 2.0;
  std::filesystem::path record_path;  ///< launch.yaml; empty: no record
  LaunchInfo info;
  bool remove_crashed_shm = true;  ///< false: leave a crashed role's segments (--keep-shm)
  std::filesystem::path shm_directory = kFastDdsShmDirectory;
  std::chrono::milliseconds watch_interval{200};         ///< how often the running roles are looked at in /proc
                                                         ///< (their segments, and whether they are stopped)
  std::chrono::milliseconds startup_watch_interval{20};  ///< the same, in a role's first startup_watch_period
  std::chrono::milliseconds startup_watch_period{3000};  ///< so that a role killed early is seen with its segment
  std::filesystem::path log_directory;  ///< each role's lines into <dir>/<role>.log, appended; empty: no files
  spdlog::level::level_enum print_level = spdlog::level::trace;  ///< with log files: the roles' log lines below
                                                                 ///< this level are not printed, only filed
};

class Supervisor {
 public:
  Supervisor(std::vector<RolePlan> plans, SupervisorOptions options, SignalChannel& signals,
             LineSink sink = print_line);
  /// SIGKILLs and reaps any role still running (only after an exception).
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Runs to the end; returns the launcher's exit status (0 or 1).
  int run();

  const std::vector<RoleRun>& roles() const { return roles_; }
  const RunState& state() const { return state_; }

 private:
  struct Pipes;

  void start_role(std::size_t index);
  void service_signals();
  void on_signal(int signal);
  void reap();
  void on_end(std::size_t index, int wait_status, long peak_rss_kb);
  void begin_stop();
  /// SIGKILL to every role still running; why says what they did (empty: a second signal).
  void kill_all(const std::string& why);
  /// For every running role whose time has come: records the shared-memory segments it holds, and logs it when
  /// it stopped or resumed.
  void watch_roles(SteadyTime now);
  /// When watch_roles has work next (nullopt: no role runs).
  std::optional<SteadyTime> next_watch() const;
  /// After a role ended by a signal: removes its dead segments (or, with remove_crashed_shm false, says they stay).
  void remove_shared_memory(const RoleRun& role);
  void read_pipe(std::size_t index, Stream stream, bool until_empty);
  void close_pipes(std::size_t index);
  bool any_running() const;
  void finish();
  void write_record();
  std::string describe_role(const RoleRun& role) const;

  std::vector<RoleRun> roles_;
  std::vector<std::unique_ptr<Pipes>> pipes_;
  SupervisorOptions options_;
  SignalChannel& signals_;
  LineSink sink_;
  RunState state_;
  bool stopping_ = false;
  std::optional<SteadyTime> kill_deadline_;     ///< SIGKILL the roles still running at this time
  std::optional<SteadyTime> give_up_deadline_;  ///< after SIGKILL: stop waiting at this time
  std::vector<SteadyTime> next_watch_;          ///< per role: look at it in /proc at this time
};

}  // namespace mrlc::launch
