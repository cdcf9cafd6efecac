// mrlc_logger: records the run of one robot into its run directory, the same files as the in-process runner.
// The role's ports, state and behaviour: logger_node.h (and README.md); here, its lifecycle.
#include <spdlog/spdlog.h>

#include <memory>

#include "logger_node.h"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const auto options = mrlc::component::parse_command_line(
      argc, argv, "logger", "MRLC logger: records every topic of the robot's run into the run directory.");
  const mrlc::LoadedConfig loaded = mrlc::component::load_configuration(options);
  const fs::path dir(options.run_dir);
  mrlc::LoggerStart start;
  try {
    start = mrlc::prepare_logger_directory(dir, loaded);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }

  std::optional<mrlc::LoggerMetadata> metadata;
  mrlc::LoggerReport report;
  std::unique_ptr<mrlc::RunRecording> recording;  // run.mcap, with recording.mcap: true
  // Closes run.mcap (the readers are gone by then: nothing is added any more) and reports it.
  const auto close_recording = [&] {
    if (!recording) return;
    recording->close({{"robot_id", std::to_string(options.robot_id)},
                      {"domain", std::to_string(options.domain)},
                      {"status", to_string(report.status)},
                      {"trials_written", std::to_string(report.recorded.trials_written)}});
    report.mcap = recording->report();
  };
  try {
    mrlc::write_text_file(dir / "config.yaml", loaded.effective_yaml);
    metadata.emplace(dir / "metadata.yaml", options, loaded, mrlc::executable_path(argv[0]));
    metadata->write_start();
    mrlc::LoggerFiles files(dir, start.resuming);
    spdlog::info("recording robot {} into {}", options.robot_id, dir.string());
    const int status = mrlc::dds::run_role(options, [&](mrlc::dds::Node& node) {
      report = mrlc::LoggerReport{};  // a new attempt starts afresh
      try {
        // Created once, on the first attempt's node (its channels need the writer profiles' QoS); a new
        // attempt (a stalled secure pairing, before any sample) records on into the same file.
        if (loaded.config.recording.mcap && !recording) {
          recording =
              std::make_unique<mrlc::RunRecording>(dir / mrlc::RunRecording::kFileName, mrlc::recording_channels(node),
                                                   mrlc::mcap_compression(loaded.config.recording.mcap_compression));
          if (!start.earlier_recording.empty())
            recording->carry_over(start.earlier_recording, static_cast<std::uint32_t>(start.first_trial));
        }
        mrlc::LoggerNode logger(loaded.config, node, files, report, start.first_trial, recording.get());
        return logger.run();
      } catch (const std::exception& e) {
        report.status = mrlc::RunStatus::failed(e.what());
        throw;  // run_role: logged, FAILED in the heartbeat, exit 1
      }
    });  // readers gone: the report is no longer touched
    close_recording();
    metadata->write_end(report);
    return status;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    try {
      report.status = mrlc::RunStatus::failed(e.what());
      close_recording();
      if (metadata) metadata->write_end(report);
    } catch (const std::exception& again) {
      spdlog::error("metadata.yaml not rewritten: {}", again.what());
    }
    return 1;
  }
}
