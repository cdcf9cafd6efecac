// What every DDS component shares: the command line, the configuration, logging, and stopping on a signal.
//
// Same shape for every role:
//   mrlc_<role> [--config F]... [--set k=v]... [--domain D] [--robot-id R] [--run-dir DIR]
//               [--log-level L] [--peer-timeout-s S] [role options] [--help]
// Lifecycle: configure and validate (exit 2 on a bad configuration), create DDS entities, wait until the
// peers it needs are matched (exit 1 naming who is missing after --peer-timeout-s), run, and on SIGINT or
// SIGTERM shut down cleanly with exit status 0.
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "mrlc/config_loader.h"
#include "mrlc/stop.h"  // stop_requested(), wait_for_stop(), ...: part of every component's lifecycle

namespace mrlc::component {

struct Options {
  std::string role;
  std::vector<std::string> configs;
  std::vector<std::string> overrides;
  int domain = 0;
  std::uint32_t robot_id = 0;
  std::string run_dir = ".";
  std::string log_level = "info";
  double peer_timeout_s = 20.0;
  /// How long a peer may stop (SIGSTOP, a VM pause, a swap storm) without ending the run: this
  /// participant's DDS lease duration (a peer silent for longer is dropped from discovery, and its
  /// endpoints unmatched, for good), and so the floor of every silence limit (silence_limit()).
  double pause_tolerance_s = 20.0;
};

/// The longest a role waits for a peer's progress before it gives up: 30 s, or the pause tolerance plus
/// 10 s if that is longer, so that a peer paused within the tolerance is always waited for.
std::chrono::steady_clock::duration silence_limit(const Options& options);

/// Notices that this process did not run for a while (SIGSTOP, a VM pause): polled by a waiting loop at
/// least every `slack`, poll() returns the time since the previous poll beyond `slack` (zero normally) and
/// logs the gap. A loop adds it to the start of its silence timers, so that its own pause is never taken
/// for its peers' silence.
class PauseDetector {
 public:
  explicit PauseDetector(std::chrono::steady_clock::duration slack = std::chrono::seconds(1)) : slack_(slack) {}
  std::chrono::steady_clock::duration poll();
  /// The time since the last poll was spent on purpose (e.g. writing files): not a pause.
  void reset() { last_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::duration slack_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

/// Parses the common options plus those `extra` adds. Exits 0 after --help, 2 on a bad command line.
/// Blocks SIGINT and SIGTERM in every thread created afterwards (call it first in main, before any DDS
/// entity exists) and starts the thread that turns them into stop_requested().
Options parse_command_line(int argc, char** argv, const std::string& role, const std::string& description,
                           const std::function<void(CLI::App&)>& extra = {});

/// Loads the layered configuration; on a refused configuration logs the reason and exits 2.
LoadedConfig load_configuration(const Options& options);

/// Realtime mode with timing.realtime_priority > 0: puts the calling thread, and so every thread it creates
/// afterwards (call it before any DDS entity exists), under SCHED_FIFO at that priority. Refused (no
/// permission): a warning, and the normal scheduler. Lockstep mode: nothing.
void use_realtime_scheduling(const TimingConfig& timing);

/// Whether the n-th occurrence (from 1) of a repeated warning is logged: the first 10, then every 1000th,
/// so that a run with many late steps says so without flooding its log.
inline bool worth_logging(std::uint64_t n) { return n <= 10 || n % 1000 == 0; }

/// Realtime mode with timing.keep_cpus_awake: one thread per CPU of the process's affinity, pinned to it,
/// looping under SCHED_IDLE (it runs only when nothing else wants that CPU, and yields to any waking
/// thread at once) until destroyed. The constructor puts each loop under SCHED_IDLE and pins it before the
/// loop starts, so every loop is settled when it returns and none ever spins under an inherited SCHED_FIFO;
/// a loop that cannot be put under SCHED_IDLE is not started, with a warning. Otherwise: nothing.
class KeepCpusAwake {
 public:
  explicit KeepCpusAwake(const TimingConfig& timing);
  ~KeepCpusAwake();
  KeepCpusAwake(const KeepCpusAwake&) = delete;
  KeepCpusAwake& operator=(const KeepCpusAwake&) = delete;
  /// The looping threads started (0 when off).
  std::size_t threads() const { return threads_.size(); }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

}  // namespace mrlc::component
