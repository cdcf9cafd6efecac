// mrlc_plant: the simulated SCARA arm, its surface and its encoders. It owns simulated time.
// The role's ports, state and behaviour: plant_node.h (and README.md); here, its lifecycle.
#include <spdlog/spdlog.h>

#include "mrlc/run_files.h"
#include "physics_engines.h"
#include "plant_node.h"

int main(int argc, char** argv) {
  const auto options = mrlc::component::parse_command_line(
      argc, argv, "plant", "MRLC plant: the simulated SCARA arm with its surface and encoders (lockstep).");
  const mrlc::LoadedConfig loaded = mrlc::component::load_configuration(options);
  const mrlc::component::KeepCpusAwake awake(loaded.config.timing);  // before SCHED_FIFO: never inherits it
  mrlc::component::use_realtime_scheduling(loaded.config.timing);
  return mrlc::dds::run_role(options, [&](mrlc::dds::Node& node) {
    mrlc::PlantNode plant(loaded.config, node, mrlc::make_physics_engine(loaded.config));
    if (const std::string model = mrlc::physics_engine_model(loaded.config); !model.empty())
      mrlc::write_text_file(std::filesystem::path(options.run_dir) / mrlc::kPhysicsEngineModelFile, model);
    if (!plant.wait_for_peers()) return 0;
    if (loaded.config.timing.mode == mrlc::TimingConfig::Mode::kRealtime) {
      spdlog::info("realtime: {} steps per second of wall clock", loaded.config.timing.realtime_rate_Hz);
      plant.run_realtime();
    } else {
      mrlc::component::wait_until_stopped();
    }
    mrlc::write_text_file(std::filesystem::path(options.run_dir) / "plant_timing.yaml", plant.timing_report());
    plant.flush();
    spdlog::info("stopped: {} samples published, {} commands received, {} rejected", node.counters().published.load(),
                 node.counters().received.load(), node.counters().rejected.load());
    return 0;
  });
}
