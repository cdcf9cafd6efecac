// mrlc_bench_inprocess: how fast the in-process experiment runs, as a ratio to real time.
//
// realtime factor = trials x N x Delta (simulated seconds) / wall seconds. Each configuration is timed
// `--repeats` times in this one run and the median is reported, for the compute alone and with the run
// files written (steps.csv dominates). Prints a table; with --out writes DIR/bench_inprocess.json (nlohmann-json:
// every figure reads back to the double computed; exit 1 when it cannot be written).
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "mrlc/analysis.h"
#include "mrlc/config_loader.h"
#include "mrlc/experiment.h"
#include "mrlc/run_files.h"
#include "physics_engines.h"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// One experiment of `trials` trials; returns wall seconds. Writes the run files into dir when given.
double time_experiment(const mrlc::Config& config, const std::filesystem::path* dir) {
  const auto start = std::chrono::steady_clock::now();
  mrlc::Experiment experiment(config, mrlc::make_physics_engine(config));
  mrlc::FeedforwardProfile feedforward = experiment.learning_law().initial_profile(), next;
  mrlc::TrialRecord record;
  std::unique_ptr<mrlc::SummaryWriter> summary;
  std::unique_ptr<mrlc::StepsWriter> steps;
  if (dir) {
    summary = std::make_unique<mrlc::SummaryWriter>(*dir / "summary.csv");
    steps = std::make_unique<mrlc::StepsWriter>(*dir / "steps.csv");
  }
  for (int k = 0; k < config.experiment.trials; ++k) {
    experiment.run_trial(k, feedforward, record);
    const mrlc::TrialSummary s = experiment.summarise(record);
    if (dir) {
      summary->write(s);
      steps->write(record);
    }
    experiment.learn(record, feedforward, next);
    feedforward.swap(next);
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::string robot = "config/seiko_tt3000.yaml", out;
  std::vector<std::string> configs, overrides;
  int trials = 20, repeats = 5;
  CLI::App app{"Speed of the in-process MRLC experiment as a ratio to real time (median of repeats)."};
  app.add_option("--robot", robot, "base configuration")->capture_default_str();
  app.add_option("--config", configs, "overlay configuration file(s)");
  app.add_option("--set", overrides, "override one value: key.path=value");
  app.add_option("--trials", trials, "trials per experiment")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--repeats", repeats, "timed repeats of each case")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--out", out, "directory for bench_inprocess.json");
  CLI11_PARSE(app, argc, argv);

  std::vector<std::string> files = {robot};
  files.insert(files.end(), configs.begin(), configs.end());
  overrides.push_back("experiment.trials=" + std::to_string(trials));
  mrlc::Config config;
  try {
    config = mrlc::load_config(files, overrides).config;
  } catch (const mrlc::ConfigError& e) {
    std::fprintf(stderr, "configuration refused: %s\n", e.what());
    return 2;
  }
  if (const std::string refused = mrlc::check_physics_engine(config); !refused.empty()) {
    std::fprintf(stderr, "configuration refused: %s\n", refused.c_str());
    return 2;
  }
  const std::string engine = config.plant.engine == mrlc::PlantConfig::Engine::kMujoco ? "mujoco" : "analytic";
  const double simulated = trials * config.task.steps * config.task.control_period_s();
  const auto scratch = std::filesystem::temp_directory_path() / ("mrlc-bench-" + std::to_string(::getpid()));

  std::vector<double> compute, with_files, check;
  for (int r = 0; r < repeats; ++r) {
    compute.push_back(time_experiment(config, nullptr));
    std::filesystem::create_directories(scratch);
    with_files.push_back(time_experiment(config, &scratch));
    std::filesystem::remove_all(scratch);
    const auto start = std::chrono::steady_clock::now();
    (void)mrlc::check_before_trials(config, mrlc::make_physics_engine(mrlc::nominal(config)));
    check.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const double compute_s = median(compute), files_s = median(with_files), check_s = median(check);
  std::printf(
      "in-process experiment (%s engine): %d trials x N = %d x Delta = %.4f s = %.1f s simulated; median of %d "
      "repeats\n",
      engine.c_str(), trials, config.task.steps, config.task.control_period_s(), simulated, repeats);
  std::printf("  %-32s %10s %14s\n", "case", "wall [s]", "x real time");
  std::printf("  %-32s %10.4f %14.0f\n", "compute only", compute_s, simulated / compute_s);
  std::printf("  %-32s %10.4f %14.0f\n", "with summary.csv + steps.csv", files_s, simulated / files_s);
  std::printf("  %-32s %10.4f %14s\n", "--check (convergence analysis)", check_s, "-");
  if (!out.empty()) {
    std::filesystem::create_directories(out);
    nlohmann::ordered_json figures;
    figures["engine"] = engine;
    figures["trials"] = trials;
    figures["simulated_s"] = simulated;
    figures["compute_wall_s"] = compute_s;
    figures["compute_realtime_factor"] = simulated / compute_s;
    figures["with_files_wall_s"] = files_s;
    figures["with_files_realtime_factor"] = simulated / files_s;
    figures["check_wall_s"] = check_s;
    figures["repeats"] = repeats;
    const auto file = std::filesystem::path(out) / "bench_inprocess.json";
    std::ofstream json(file);
    json << figures.dump(2) << '\n';
    if (!json) {
      std::fprintf(stderr, "cannot write %s\n", file.c_str());
      return 1;
    }
  }
  return 0;
}
