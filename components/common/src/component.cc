#include "mrlc/component.h"

#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <future>

namespace mrlc::component {

Options parse_command_line(int argc, char** argv, const std::string& role, const std::string& description,
                           const std::function<void(CLI::App&)>& extra) {
  Options options;
  options.role = role;
  CLI::App app{description};
  app.add_option("--config", options.configs, "configuration file(s), applied in order, key by key")->required();
  app.add_option("--set", options.overrides, "override one value: key.path=value (YAML), after all files");
  app.add_option("--domain", options.domain, "DDS domain id")->capture_default_str()->check(CLI::Range(0, 232));
  app.add_option("--robot-id", options.robot_id, "robot id: selects the robot's topics")->capture_default_str();
  app.add_option("--run-dir", options.run_dir, "run directory (logs, state, records)")->capture_default_str();
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  app.add_option("--role", options.role, "the role this process fills (for logs and status)")->capture_default_str();
  app.add_option("--peer-timeout-s", options.peer_timeout_s, "how long to wait for the peers to match")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--pause-tolerance-s", options.pause_tolerance_s,
                 "how long a peer may stop (SIGSTOP, VM pause) without ending the run: the DDS lease duration")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3600.0));
  if (extra) extra(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::exit(app.exit(e) == 0 ? 0 : 2);
  }
  spdlog::set_level(spdlog::level::from_str(options.log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [%l] %v");
  start_signal_thread([](const char* signal) { spdlog::info("received {}, stopping", signal); });
  return options;
}

LoadedConfig load_configuration(const Options& options) {
  try {
    return load_config(options.configs, options.overrides);
  } catch (const ConfigError& e) {
    spdlog::error("configuration refused: {}", e.what());
    std::exit(2);
  }
}

std::chrono::steady_clock::duration silence_limit(const Options& options) {
  const auto tolerance = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options.pause_tolerance_s + 10.0));
  return std::max<std::chrono::steady_clock::duration>(std::chrono::seconds(30), tolerance);
}

std::chrono::steady_clock::duration PauseDetector::poll() {
  const auto now = std::chrono::steady_clock::now();
  const auto gap = now - last_;
  last_ = now;
  if (gap <= slack_) return std::chrono::steady_clock::duration::zero();
  spdlog::warn(
      "this process did not run for {:.1f} s (stopped, or the machine paused): its silence timers "
      "leave that time out",
      std::chrono::duration<double>(gap).count());
  return gap - slack_;
}

void use_realtime_scheduling(const TimingConfig& timing) {
  if (timing.mode != TimingConfig::Mode::kRealtime || timing.realtime_priority == 0) return;
  sched_param param{};
  param.sched_priority = timing.realtime_priority;
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
    spdlog::warn(
        "SCHED_FIFO priority {} refused ({}): normal scheduling, so busy cores can make steps late "
        "(run as root or with CAP_SYS_NICE, or set timing.realtime_priority: 0 to silence this)",
        timing.realtime_priority, std::strerror(errno));
    return;
  }
  spdlog::info("realtime: SCHED_FIFO priority {} for the control path's threads", timing.realtime_priority);
}

KeepCpusAwake::KeepCpusAwake(const TimingConfig& timing) {
  if (timing.mode != TimingConfig::Mode::kRealtime || !timing.keep_cpus_awake) return;
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) {
    spdlog::warn("timing.keep_cpus_awake: cannot read the CPU affinity ({}): CPUs may halt between steps",
                 std::strerror(errno));
    return;
  }
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (!CPU_ISSET(cpu, &allowed)) continue;
    // The loop waits at a gate until this thread has put it under SCHED_IDLE and pinned it: it never spins
    // at another policy (it would compete with the control path), and the constructor returns with every
    // loop settled, not about to be.
    std::promise<bool> gate;
    std::thread loop([this, open = gate.get_future()]() mutable {
      if (!open.get()) return;
      // A plain load, no pause instruction: on a virtual machine a pausing loop can make the host
      // deschedule the CPU (pause-loop exiting), the very halt this avoids.
      while (!stop_.load(std::memory_order_relaxed)) {
      }
    });
    sched_param none{};
    const int refused = pthread_setschedparam(loop.native_handle(), SCHED_IDLE, &none);
    if (refused != 0) {
      gate.set_value(false);
      loop.join();
      spdlog::warn("timing.keep_cpus_awake: SCHED_IDLE refused on CPU {} ({}): no loop there", cpu,
                   std::strerror(refused));
      continue;
    }
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    if (const int error = pthread_setaffinity_np(loop.native_handle(), sizeof one, &one); error != 0)
      spdlog::warn("timing.keep_cpus_awake: cannot pin the loop to CPU {} ({})", cpu, std::strerror(error));
    gate.set_value(true);
    threads_.push_back(std::move(loop));
  }
  spdlog::info("realtime: keeping {} CPU(s) awake (a loop under SCHED_IDLE on each, timing.keep_cpus_awake)",
               threads_.size());
}

KeepCpusAwake::~KeepCpusAwake() {
  stop_ = true;
  for (std::thread& t : threads_) t.join();
}

}  // namespace mrlc::component
