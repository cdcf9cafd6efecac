// mrlc_bench_engines: what one control period costs in each physics engine, analytic and MuJoCo.
//
// One trial of the configured task (N = task.steps periods) under the PD servo (44) toward the reference
// (53) from its start, the same inputs for every engine: analytic (Plant, our RK4), mujoco hertz (the
// configured surface law through the passive callback) and mujoco native (MuJoCo's contact, linearised at
// task_contact_force). Each engine runs the trial --repeats times; a repeat's cost is its wall time over N
// (reset excluded) and the median is reported, with its ratio to the analytic one. Plain text lines
//
//   engine analytic step_us 3.21
//   ratio mujoco_hertz/analytic 27.4
//
// and with --json FILE the same figures (nlohmann-json). Exit 1 when FILE cannot be written, 2 for a refused
// configuration. A benchmark, not a test: nothing here asserts a time.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "mrlc/config_loader.h"
#include "mrlc/mujoco/mjcf.h"
#include "mrlc/mujoco/mujoco_engine.h"
#include "mrlc/plant.h"
#include "mrlc/reference_trajectory.h"
#include "mrlc/servo.h"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// One closed-loop trial; returns the wall time per control period [us]. `sink` keeps the result alive.
template <class Engine>
double time_trial(Engine& engine, const mrlc::Config& config, double& sink) {
  const mrlc::ReferenceTrajectory reference(config.task);
  const mrlc::ServoLaw servo(config.servo);
  const int n = config.task.steps;
  engine.reset(reference.at_step(0).state(), config.surface.height_m);
  const auto start = std::chrono::steady_clock::now();
  for (int j = 0; j < n; ++j) {
    const mrlc::Vec3 u = servo.command(reference.at_step(j).state(), engine.state(), config.learning.bias_m0);
    engine.step(u, mrlc::Vec3::Zero());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  sink += engine.state()[0] + engine.contact_force()[0];
  return 1e6 * seconds / n;
}

struct Result {
  std::string name;
  std::vector<double> step_us;
};

}  // namespace

int main(int argc, char** argv) {
  std::string robot = "config/seiko_tt3000.yaml", json;
  std::vector<std::string> configs, overrides;
  int repeats = 5;
  CLI::App app{"Cost of one control period in each physics engine (median of repeats of one trial)."};
  app.add_option("--robot", robot, "base configuration")->capture_default_str();
  app.add_option("--config", configs, "overlay configuration file(s)");
  app.add_option("--set", overrides, "override one value: key.path=value");
  app.add_option("--repeats", repeats, "timed repeats of the trial per engine")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--json", json, "also write the figures to this file");
  CLI11_PARSE(app, argc, argv);

  std::vector<std::string> files = {robot};
  files.insert(files.end(), configs.begin(), configs.end());
  mrlc::Config config;
  try {
    config = mrlc::load_config(files, overrides).config;
  } catch (const mrlc::ConfigError& e) {
    std::fprintf(stderr, "configuration refused: %s\n", e.what());
    return 2;
  }
  const double dt = config.task.control_period_s();
  const double nominal = mrlc::task_contact_force(config);
  for (const mrlc::MujocoContact contact : {mrlc::MujocoContact::kHertz, mrlc::MujocoContact::kNative}) {
    const std::string refusal = mrlc::mujoco_check(config.plant, config.surface, dt, contact, nominal);
    if (!refusal.empty()) {
      std::fprintf(stderr, "%s\n", refusal.c_str());
      return 2;
    }
  }

  mrlc::Plant analytic(config.plant, config.surface, dt);
  mrlc::MujocoEngine hertz(config.plant, config.surface, dt, mrlc::MujocoContact::kHertz);
  mrlc::MujocoEngine native(config.plant, config.surface, dt, mrlc::MujocoContact::kNative, nominal);
  std::vector<Result> results = {{"analytic", {}}, {"mujoco_hertz", {}}, {"mujoco_native", {}}};
  double sink = 0.0;
  // Interleaved, so that a slow phase of the machine falls on every engine alike.
  for (int r = 0; r < repeats; ++r) {
    results[0].step_us.push_back(time_trial(analytic, config, sink));
    results[1].step_us.push_back(time_trial(hertz, config, sink));
    results[2].step_us.push_back(time_trial(native, config, sink));
  }
  for (const mrlc::MujocoEngine* engine : {&hertz, &native})
    if (!engine->fault().empty()) {
      std::fprintf(stderr, "%s: %s\n", mrlc::to_string(engine->contact()), engine->fault().c_str());
      return 1;
    }

  const double base = median(results[0].step_us);
  nlohmann::json out;
  out["mujoco_version"] = mrlc::mujoco_version();
  out["steps"] = config.task.steps;
  out["substeps"] = config.plant.substeps;
  out["repeats"] = repeats;
  std::printf("mujoco %s steps %d substeps %d repeats %d\n", mrlc::mujoco_version().c_str(), config.task.steps,
              config.plant.substeps, repeats);
  for (const Result& result : results) {
    const double m = median(result.step_us);
    std::printf("engine %s step_us %.3f\n", result.name.c_str(), m);
    out["engines"][result.name] = {{"step_us", m}, {"step_us_repeats", result.step_us}};
  }
  for (std::size_t i = 1; i < results.size(); ++i) {
    const double ratio = median(results[i].step_us) / base;
    std::printf("ratio %s/analytic %.2f\n", results[i].name.c_str(), ratio);
    out["ratios"][results[i].name + "/analytic"] = ratio;
  }
  out["checksum"] = sink;  // the trials' end states: keeps them from being optimised away
  if (!json.empty()) {
    std::ofstream file(json);
    file << out.dump(2) << "\n";
    if (!file) {
      std::fprintf(stderr, "cannot write %s\n", json.c_str());
      return 1;
    }
  }
  return 0;
}
