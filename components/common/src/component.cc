#include "mrlc/component.h"

#include <sched.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstring>
#include <cstdlib>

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

void use_realtime_scheduling(const TimingConfig& timing) {
  if (timing.mode != TimingConfig::Mode::kRealtime || timing.realtime_priority == 0) return;
  sched_param param{};
  param.sched_priority = timing.realtime_priority;
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
    spdlog::warn("SCHED_FIFO priority {} refused ({}): normal scheduling, so busy cores can make steps late "
                 "(run as root or with CAP_SYS_NICE, or set timing.realtime_priority: 0 to silence this)",
                 timing.realtime_priority, std::strerror(errno));
    return;
  }
  spdlog::info("realtime: SCHED_FIFO priority {} for the control path's threads", timing.realtime_priority);
}

}  // namespace mrlc::component
