// mrlc_bench_law: how long the model-based learning update takes between two trials, beside a trial.
//
// For each configuration (the default robot with a scenario overlay and learning.law: model_based), runs
// --trials trials of the law and times, on every trial's record, the whole update (norm_optimal and
// gradient), and its parts: the linearisation of the learner's model along the trial (analytic Jacobians)
// and one Riccati solve of the norm-optimal step. Each figure is the median over the trials of the median of
// --repeats timings. Compare with a trial's wall time in lockstep (deploy/bench: experiment_wall_s / 20).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "mrlc/config_loader.h"
#include "mrlc/experiment.h"
#include "mrlc/model_based_law.h"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <typename F>
double time_ms(int repeats, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  return median(t);
}

}  // namespace

int main(int argc, char** argv) {
  std::string robot = "config/seiko_tt3000.yaml";
  std::vector<std::string> scenarios = {"", "stiff-surface"};
  int trials = 10, repeats = 5;
  bool dense = false;
  CLI::App app{"Speed of the model-based learning update (learning.law: model_based) against a trial."};
  app.add_option("--robot", robot, "base configuration")->capture_default_str();
  app.add_option("--scenario", scenarios, "scenario overlays of config/scenarios ('' = the default)");
  app.add_option("--trials", trials, "trials of the law per configuration")->check(CLI::PositiveNumber);
  app.add_option("--repeats", repeats, "timings per trial, the median is kept")->check(CLI::PositiveNumber);
  app.add_flag("--dense", dense, "also time the same step as a dense solve of the 3N x 3N normal equations, once");
  CLI11_PARSE(app, argc, argv);

  const std::string config_dir = robot.substr(0, robot.find_last_of('/') + 1);
  std::printf("%-14s | %10s | %12s | %12s | %12s | %10s   (ms, median over %d trials of the median of %d)\n",
              "scenario", "trial", "norm_optimal", "gradient", "linearise", "riccati", trials, repeats);
  for (const std::string& scenario : scenarios) {
    std::vector<std::string> files = {robot};
    if (!scenario.empty()) files.push_back(config_dir + "scenarios/" + scenario + ".yaml");
    mrlc::Config config;
    mrlc::Config gradient;
    try {
      config = mrlc::load_config(files, {"learning.law=model_based"}).config;
      gradient = mrlc::load_config(files, {"learning.law=model_based", "learning.model_based.update=gradient"}).config;
    } catch (const mrlc::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
    mrlc::Experiment experiment(config);
    const mrlc::ModelBasedLaw law(config), gradient_law(gradient);
    mrlc::FeedforwardProfile m = experiment.learning_law().initial_profile(), next, scratch;
    mrlc::TrialRecord record;
    std::vector<double> trial_ms, update_ms, gradient_ms, linearise_ms, riccati_ms;
    for (int k = 0; k < trials; ++k) {
      // Each repeat on a fresh copy: the plant's lockstep protocol runs a trial once (START k after k - 1).
      std::vector<mrlc::Experiment> copies(static_cast<std::size_t>(repeats), experiment);
      std::size_t copy = 0;
      trial_ms.push_back(time_ms(repeats, [&] { copies[copy++].run_trial(k, m, record); }));
      experiment.run_trial(k, m, record);
      update_ms.push_back(time_ms(repeats, [&] { law.update(record, m, scratch); }));
      gradient_ms.push_back(time_ms(repeats, [&] { gradient_law.update(record, m, scratch); }));
      mrlc::LiftedSystem system;
      linearise_ms.push_back(time_ms(repeats, [&] { system = law.linearise(record); }));
      mrlc::Profile w(static_cast<std::size_t>(record.steps())), dm;
      for (std::size_t j = 0; j < w.size(); ++j) w[j] = mrlc::impedance_error_2(record.impedance_error[j]);
      riccati_ms.push_back(time_ms(repeats, [&] { law.linear_step(system, w, dm); }));
      law.update(record, m, next);
      m.swap(next);
    }
    if (dense) {
      // (P'QP + lambda I) dm = -P'Q w with P formed: what the Riccati recursion avoids.
      const mrlc::LiftedSystem system = law.linearise(record);
      Eigen::VectorXd w(3 * record.steps());
      for (int j = 0; j < record.steps(); ++j)
        w.segment<3>(3 * j) = mrlc::impedance_error_2(record.impedance_error[static_cast<std::size_t>(j)]);
      const double ms = time_ms(1, [&] {
        const Eigen::MatrixXd P = system.dense();
        Eigen::MatrixXd QP = P;
        for (int j = 0; j < record.steps(); ++j) QP.middleRows<3>(3 * j) = law.weight() * P.middleRows<3>(3 * j);
        Eigen::MatrixXd normal = P.transpose() * QP;
        normal.diagonal().array() += config.learning.model_based.lambda;
        const Eigen::VectorXd dm = normal.ldlt().solve(-(QP.transpose() * w));
        if (!dm.allFinite()) std::fprintf(stderr, "dense solve not finite\n");
      });
      std::printf("%-14s   dense solve of the same step, %d unknowns: %.0f ms\n", "", 3 * record.steps(), ms);
    }
    std::printf("%-14s | %10.2f | %12.2f | %12.2f | %12.2f | %10.2f\n", scenario.empty() ? "default" : scenario.c_str(),
                median(trial_ms), median(update_ms), median(gradient_ms), median(linearise_ms), median(riccati_ms));
  }
  return 0;
}
