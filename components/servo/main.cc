// mrlc_servo: the servo law (44), PD plus the learned feedforward m_k of the current trial.
// The role's ports, state and behaviour: servo_node.h (and README.md); here, its lifecycle.
#include <spdlog/spdlog.h>

#include "servo_node.h"

int main(int argc, char** argv) {
  const auto options =
      mrlc::component::parse_command_line(argc, argv, "servo", "MRLC servo: PD law (44) plus the learned feedforward.");
  const mrlc::LoadedConfig loaded = mrlc::component::load_configuration(options);
  const mrlc::component::KeepCpusAwake awake(loaded.config.timing);  // before SCHED_FIFO: never inherits it
  mrlc::component::use_realtime_scheduling(loaded.config.timing);
  return mrlc::dds::run_role(options, [&](mrlc::dds::Node& node) {
    mrlc::ServoNode servo(loaded.config, node);
    if (!servo.wait_for_peers()) return 0;
    mrlc::component::wait_until_stopped();
    servo.flush();
    spdlog::info("stopped: {} commands, {} joint states received ({} delivered slowly), {} rejected",
                 node.counters().published.load(), node.counters().received.load(), servo.slow_deliveries(),
                 node.counters().rejected.load());
    return 0;
  });
}
