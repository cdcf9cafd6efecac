// mrlc_force_replay: a force sensor that replays recorded readings instead of a modelled noise.
//
//   mrlc_force_replay --trace FILE [common options]        f_hat = f + the recorded noise
//   mrlc_force_replay --recording RUN.mcap [common options] f_hat = the recorded run's f_hat
//
// --trace: CSV with the header n1,n2,n3 and one row of noise [N] per sample. Sample j of trial k adds row
// (k (N + 1) + j) mod rows, so a trace of one trial's N + 1 rows repeats every trial (replayed_noise.h).
// --recording: the measured forces of another run (its mrlc/robot<R>/force_trace: the logger's run.mcap, or
// an mrlc_topic record file); sample (k, j) reads the recorded f_hat_k(j) whatever the new true force, paced
// by the new run's plant_trace (recorded_readings.h). At the end it logs at how many steps the new true
// force differed from the recorded one (the file's plant_trace).
// Exactly one of the two. A malformed trace or recording, or one that does not cover the run, is refused at
// start (exit 2) with its file and reason.
#include <spdlog/spdlog.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "force_sensor_node.h"
#include "recorded_readings.h"
#include "replayed_noise.h"

int main(int argc, char** argv) {
  std::string trace, recording;
  const auto options = mrlc::component::parse_command_line(
      argc, argv, "force_sensor",
      "MRLC force sensor replaying recorded readings: a noise trace (CSV n1,n2,n3) added to the true force, or "
      "the measured forces of a recorded run (MCAP).",
      [&](CLI::App& app) {
        auto* source = app.add_option_group("readings", "exactly one of --trace and --recording");
        auto* csv = source->add_option("--trace", trace, "noise trace, CSV with header n1,n2,n3 [N]");
        source
            ->add_option("--recording", recording,
                         "a recorded run (MCAP: the logger's run.mcap or mrlc_topic record): its force_trace "
                         "played as the readings")
            ->excludes(csv);
        source->require_option(1);
      });
  const mrlc::LoadedConfig loaded = mrlc::component::load_configuration(options);
  const mrlc::Config& config = loaded.config;
  if (!recording.empty()) {
    std::shared_ptr<const mrlc::force_replay::RecordedRun> run;
    try {
      run = std::make_shared<const mrlc::force_replay::RecordedRun>(mrlc::force_replay::RecordedRun::load(
          recording, {options.robot_id, config.experiment.trials, config.task.steps}));
    } catch (const std::runtime_error& e) {
      spdlog::error("recording refused: {}", e.what());
      return 2;
    }
    spdlog::info("replaying the measured forces of {}, trials 0-{} of N = {}", recording, run->trials() - 1,
                 run->steps());
    if (!run->note().empty()) spdlog::info("{}", run->note());
    const mrlc::force_replay::RecordedReadings readings(run);  // its copies share the comparison
    const int status = mrlc::ForceSensorNode<mrlc::force_replay::RecordedReadings>::run(options, config, readings);
    const mrlc::force_replay::Comparison c = readings.comparison();
    if (c.differing > 0)
      spdlog::warn("{}", readings.summary());
    else
      spdlog::info("{}", readings.summary());
    return status;
  }
  try {
    mrlc::force_replay::ReplayedNoise noise(trace, config.task.steps);
    return mrlc::ForceSensorNode<mrlc::force_replay::ReplayedNoise>::run(options, config, std::move(noise));
  } catch (const std::runtime_error& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
