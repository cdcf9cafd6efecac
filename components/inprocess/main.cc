// mrlc_inprocess: the paper's experiment in a single process, no DDS.
//
//   mrlc_inprocess [--robot F] [--config F]... [--set k=v]... [--trials K] [--out DIR]   run trials
//   mrlc_inprocess --check [--robot F] [--config F]... [--set k=v]...                    analysis only
//
// Exit status: 0 success (or convergence predicted, with --check), 1 failure at run time (or convergence
// not predicted, with --check, numerical instability included), 2 a refused command line, configuration
// or run directory (checked before anything runs: nothing was run).
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mrlc/analysis.h"
#include "mrlc/config_loader.h"
#include "mrlc/experiment.h"
#include "mrlc/kernels/logger_kernel.h"
#include "mrlc/run_files.h"
#include "mrlc/table.h"
#include "physics_engines.h"

namespace {

struct Options {
  std::string robot = "config/seiko_tt3000.yaml";
  std::vector<std::string> configs;
  std::vector<std::string> overrides;
  std::optional<int> trials;
  std::optional<std::uint64_t> seed;
  std::string out;
  bool check = false;
  bool no_steps = false;
  bool quiet = false;
  std::string log_level = "info";
};

/// The convergence analysis before trial 0, which holds two dense matrices of at least (3N)^2 doubles.
mrlc::ConvergenceAnalysis analyse_before_trials(const mrlc::Config& config) {
  try {
    return mrlc::check_before_trials(config, mrlc::make_physics_engine(mrlc::nominal(config)));
  } catch (const std::bad_alloc&) {
    const double lifted = 3.0 * config.task.steps;
    throw std::runtime_error("out of memory in the convergence analysis: its lifted map of a " +
                             std::to_string(config.task.steps) + "-step trial (task.steps) needs at least " +
                             std::to_string(static_cast<long long>(2.0 * lifted * lifted * sizeof(double) / 1e6)) +
                             " MB");
  }
}

int run_check(const mrlc::LoadedConfig& loaded) {
  spdlog::info("analysing a nominal trial 0 (no noise or disturbance, feedforward m_0)");
  const mrlc::ConvergenceAnalysis analysis = analyse_before_trials(loaded.config);
  std::fputs(mrlc::format_analysis(analysis).c_str(), stdout);
  return analysis.converges ? 0 : 1;
}

/// Creates the run directory, takes its lock (held in `lock` until the run ends) and writes config.yaml into
/// it, before anything runs: a directory that cannot be created or written, that another process is writing,
/// or that already holds a run, is refused like a configuration (exit 2).
std::filesystem::path prepare_run_directory(const mrlc::LoadedConfig& loaded, const Options& options,
                                            std::optional<mrlc::RunDirectoryLock>& lock) {
  namespace fs = std::filesystem;
  const fs::path dir = options.out.empty() ? mrlc::default_run_directory() : fs::path(options.out);
  lock.emplace(dir, "mrlc_inprocess");  // before anything in it is looked at or changed
  mrlc::create_run_directory(dir);
  mrlc::write_text_file(dir / "config.yaml", loaded.effective_yaml);
  return dir;
}

/// The logger's path in process: the logger kernel takes what the DDS logger would receive of trial k
/// (START, m_k, the traces, the summary) and hands out what is written, as the logger's does. Once a trial
/// holds what the DDS learner stops on (a non-finite summary or m_{k+1}), the rest is written directly:
/// the in-process run records a diverging run to its end (deploy/study draws them).
class InProcessRecording {
 public:
  InProcessRecording(const mrlc::Config& config, mrlc::TrialFiles& files, mrlc::LoggerKernel::Time now)
      : kernel_(config, 0, std::chrono::hours(1), now), files_(files), now_(now), steps_(config.task.steps) {}

  /// Trial k starts under m_k: what the learner publishes first.
  void begin(int k, const mrlc::FeedforwardProfile& m) {
    if (direct_) return;
    check(kernel_.start(k, steps_, now_), "START", k);
    check(kernel_.profile(k, m, now_), "m_k", k);
  }
  /// Trial k ran and was learned from: its traces and summary in, then the trial the kernel hands out is
  /// written (steps.csv rows on disk before the summary row).
  void end(const mrlc::TrialRecord& record, const mrlc::LearnerOutcome& outcome, const std::vector<double>& extra) {
    if (direct_ || outcome.refused) {
      direct_ = true;
      return write(record, outcome.summary, extra);
    }
    const int k = record.trial;
    check(kernel_.take_traces(record, now_), "traces", k);
    check(kernel_.summary(outcome.summary, 0, now_), "summary", k);
    if (kernel_.poll(now_).kind != mrlc::LoggerKernel::Action::kWrite)
      throw std::logic_error("trial " + std::to_string(k) + ": the logger kernel does not hand it out whole (" +
                             kernel_.describe_missing(k) + " missing)");
    mrlc::LoggerKernel::Slot& slot = kernel_.begin_write();
    const mrlc::LoggerKernel::Written written = kernel_.prepare(slot);
    write(*written.record, written.summary, extra);
    kernel_.end_write(slot, written);
  }

 private:
  /// A sample of this process's own that the kernel refuses is a bug, not an input.
  void check(const char* refused, const char* what, int k) const {
    if (refused != nullptr)
      throw std::logic_error(std::string("trial ") + std::to_string(k) + ": the logger kernel refuses the " + what +
                             ": " + refused +
                             (kernel_.integrity_error().empty() ? "" : "; " + kernel_.integrity_error()));
  }
  void write(const mrlc::TrialRecord& record, const mrlc::TrialSummary& summary, const std::vector<double>& extra) {
    try {
      files_.write(record, summary, extra);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string(e.what()) +
                               ": mrlc_inprocess does not resume; remove the cause and run it again into a new "
                               "--out (a distributed run resumes: deploy/launch --resume --out DIR)");
    }
  }

  mrlc::LoggerKernel kernel_;
  mrlc::TrialFiles& files_;
  const mrlc::LoggerKernel::Time now_;  // every sample is in when it is asked for: no timeouts run
  const int steps_;
  bool direct_ = false;
};

int run_trials(const mrlc::LoadedConfig& loaded, const Options& options, const std::filesystem::path& dir) {
  const mrlc::Config& config = loaded.config;
  spdlog::info("run directory {}", dir.string());

  const auto before = analyse_before_trials(config);
  mrlc::write_text_file(dir / "analysis.txt", mrlc::format_analysis(before));
  spdlog::info("before trial 0: {}", before.verdict);
  if (!before.converges) spdlog::warn("running anyway; the analysis does not predict convergence");

  std::vector<std::string> extra;
  if (config.analysis.lifted_each_trial) extra = {"lifted_peak_growth", "lifted_horizon_ratio"};
  mrlc::TrialFiles files(dir, extra, /*steps=*/!options.no_steps, /*append=*/false);

  // The plant, force noise and servo kernels run the trial (Experiment::run_trial); the learner kernel
  // starts it and learns from it, as the DDS learner does; the logger kernel records it, as the DDS
  // logger's does.
  mrlc::Experiment experiment(config, mrlc::make_physics_engine(config));
  if (const std::string model = mrlc::physics_engine_model(config); !model.empty())
    mrlc::write_text_file(dir / mrlc::kPhysicsEngineModelFile, model);  // the run, reproducible in the engine's viewer
  if (config.plant.engine != mrlc::PlantConfig::Engine::kAnalytic)
    spdlog::info("plant engine: {}", experiment.engine().name());
  mrlc::LearnerKernel& learner = experiment.learner();
  const auto start = std::chrono::steady_clock::now();
  InProcessRecording recording(config, files, start);
  mrlc::TrialRecord record;
  int refused = 0;
  if (!options.quiet) mrlc::print_table_header(stdout);
  while (!learner.done()) {
    const int k = learner.next_trial();
    const mrlc::FeedforwardProfile& m = learner.start_trial();
    recording.begin(k, m);
    experiment.run_trial(k, m, record);
    const mrlc::LearnerOutcome outcome = learner.finish_trial(record);
    if (outcome.refused && refused++ == 0)
      spdlog::warn("{}: recorded all the same (the DDS learner stops on this)", outcome.refused.message());
    std::vector<double> extra_values;
    if (config.analysis.lifted_each_trial) {
      const auto after = mrlc::analyse_convergence(experiment, record, config.analysis);
      extra_values = {after.peak_growth, after.horizon_ratio};
    }
    recording.end(record, outcome, extra_values);
    if (!options.quiet) mrlc::print_table_row(stdout, outcome.summary);
  }
  if (refused > 1) spdlog::warn("{} trials held non-finite figures or produced a non-finite m", refused);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double simulated = config.experiment.trials * config.task.steps * config.task.control_period_s();
  spdlog::info("{} trials, {:.1f} s simulated in {:.2f} s wall ({:.0f}x real time); results in {}",
               config.experiment.trials, simulated, wall, simulated / wall, dir.string());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{
      "MRLC experiment in one process (no DDS): trials of the discrete-time model reference learning "
      "controller on the simulated SCARA arm."};
  app.add_option("--robot", options.robot, "base configuration: the robot and its task")->capture_default_str();
  app.add_option("--config", options.configs, "overlay configuration file(s), applied in order, key by key");
  app.add_option("--set", options.overrides, "override one value: key.path=value (YAML), after all files");
  app.add_option("--trials", options.trials, "number of trials (experiment.trials)")->check(CLI::PositiveNumber);
  app.add_option("--seed", options.seed, "random seed (experiment.seed)");
  app.add_option("--out", options.out, "run directory (default runs/<UTC timestamp>)");
  app.add_flag("--check", options.check, "print the convergence analysis and exit: 0 if convergence is predicted");
  app.add_flag("--no-steps", options.no_steps, "do not write steps.csv");
  app.add_flag("--quiet", options.quiet, "no live table");
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn, error, off")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  }
  spdlog::set_level(spdlog::level::from_str(options.log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

  std::vector<std::string> files = {options.robot};
  files.insert(files.end(), options.configs.begin(), options.configs.end());
  std::vector<std::string> overrides = options.overrides;
  if (options.trials) overrides.push_back("experiment.trials=" + std::to_string(*options.trials));
  if (options.seed) overrides.push_back("experiment.seed=" + std::to_string(*options.seed));

  mrlc::LoadedConfig loaded;
  try {
    loaded = mrlc::load_config(files, overrides);
  } catch (const mrlc::ConfigError& e) {
    spdlog::error("configuration refused: {}", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    spdlog::error("configuration refused: out of memory while loading it");
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("configuration refused: {}", e.what());
    return 2;
  }
  if (const std::string refused = mrlc::check_physics_engine(loaded.config); !refused.empty()) {
    spdlog::error("configuration refused: {}", refused);
    return 2;
  }
  std::filesystem::path dir;
  std::optional<mrlc::RunDirectoryLock> lock;  // held until the run ends
  if (!options.check) {
    try {
      dir = prepare_run_directory(loaded, options, lock);
    } catch (const std::exception& e) {
      spdlog::error("run directory refused: {}", e.what());
      return 2;
    }
  }
  try {
    return options.check ? run_check(loaded) : run_trials(loaded, options, dir);
  } catch (const std::bad_alloc&) {
    spdlog::error("out of memory");
    return 1;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
