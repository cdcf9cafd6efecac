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
  // A run directory that holds trials, or a learner state, is a run to resume (mrlc_launch --resume has made
  // its files agree): append from the learner's next trial. A directory without them is a new run.
  bool resuming = false;
  int first_trial = 0;
  try {
    for (const char* file : {"summary.csv", "steps.csv", "learner_state.csv", "learner_state.next.csv"})
      resuming = resuming || fs::exists(dir / file);
    if (resuming) {
      first_trial =
          mrlc::prepare_resume(dir, loaded.config.task.steps, /*with_steps=*/true, /*repair=*/false).next_trial;
      std::ifstream previous(dir / "config.yaml");
      const std::string before((std::istreambuf_iterator<char>(previous)), std::istreambuf_iterator<char>());
      if (before != loaded.effective_yaml)
        throw std::runtime_error("cannot resume " + dir.string() + " with another configuration than its config.yaml");
      if (fs::exists(dir / "metadata.yaml"))
        fs::rename(dir / "metadata.yaml", dir / ("metadata.until-trial-" + std::to_string(first_trial) + ".yaml"));
      if (fs::exists(dir / mrlc::logger::RunRecording::kFileName))  // the first part's recording stays as it is
        fs::rename(dir / mrlc::logger::RunRecording::kFileName,
                   dir / ("run.until-trial-" + std::to_string(first_trial) + ".mcap"));
      spdlog::info("resuming the run in {} at trial {}", dir.string(), first_trial);
    } else {
      mrlc::create_run_directory(dir);
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }

  std::optional<mrlc::logger::Metadata> metadata;
  mrlc::logger::Report report;
  std::unique_ptr<mrlc::logger::RunRecording> recording;  // run.mcap, with recording.mcap: true
  // Closes run.mcap (the readers are gone by then: nothing is added any more) and reports it.
  const auto close_recording = [&] {
    if (!recording) return;
    recording->close({{"robot_id", std::to_string(options.robot_id)},
                      {"domain", std::to_string(options.domain)},
                      {"status", report.status},
                      {"trials_written", std::to_string(report.recorded.trials_written)}});
    report.mcap = recording->report();
  };
  try {
    mrlc::write_text_file(dir / "config.yaml", loaded.effective_yaml);
    metadata.emplace(dir / "metadata.yaml", options, loaded, mrlc::logger::executable_path(argv[0]));
    metadata->write_start();
    mrlc::logger::RunFiles files(dir, resuming);
    spdlog::info("recording robot {} into {}", options.robot_id, dir.string());
    const int status = mrlc::dds::run_role(options, [&](mrlc::dds::Node& node) {
      report = mrlc::logger::Report{};  // a new attempt starts afresh
      try {
        // Created once, on the first attempt's node (its channels need the writer profiles' QoS); a new
        // attempt (a stalled secure pairing, before any sample) records on into the same file.
        if (loaded.config.recording.mcap && !recording)
          recording = std::make_unique<mrlc::logger::RunRecording>(dir / mrlc::logger::RunRecording::kFileName,
                                                                   mrlc::logger::recording_channels(node));
        mrlc::logger::Recorder recorder(loaded.config, node, files, report, first_trial, recording.get());
        return recorder.run();
      } catch (const std::exception& e) {
        report.status = std::string("failed: ") + e.what();
        throw;  // run_role: logged, FAILED in the heartbeat, exit 1
      }
    });  // readers gone: the report is no longer touched
    close_recording();
    metadata->write_end(report);
    return status;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    try {
      report.status = std::string("failed: ") + e.what();
      close_recording();
      if (metadata) metadata->write_end(report);
    } catch (const std::exception& again) {
      spdlog::error("metadata.yaml not rewritten: {}", again.what());
    }
    return 1;
  }
}
