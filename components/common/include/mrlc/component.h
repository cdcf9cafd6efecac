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
/// thread at once) until destroyed. Create it before use_realtime_scheduling: the loops must never inherit
/// SCHED_FIFO; a thread that cannot switch to SCHED_IDLE ends at once, with a warning. Otherwise: nothing.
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
