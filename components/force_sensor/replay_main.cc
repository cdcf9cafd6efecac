// mrlc_force_replay: a force sensor that adds a recorded noise trace instead of a modelled one.
//
//   mrlc_force_replay --trace FILE [common options]
//
// FILE is CSV with the header n1,n2,n3 and one row of noise [N] per sample. Sample j of trial k adds row
// (k (N + 1) + j) mod rows, so a trace of one trial's N + 1 rows repeats every trial. A malformed trace is
// refused at start (exit 2) with its file, line and reason.
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "force_sensor_node.h"

namespace {

class ReplayedNoise {
 public:
  ReplayedNoise(const std::string& path, int steps) : samples_per_trial_(steps + 1) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot read the noise trace");
    std::string line;
    if (!std::getline(in, line) || line.rfind("n1,n2,n3", 0) != 0)
      throw std::runtime_error(path + ":1: expected the header n1,n2,n3");
    for (int number = 2; std::getline(in, line); ++number) {
      if (line.empty()) continue;
      std::istringstream fields(line);
      mrlc::Vec3 n;
      char comma = 0;
      if (!(fields >> n[0] >> comma >> n[1] >> comma >> n[2]) || !n.allFinite())
        throw std::runtime_error(path + ":" + std::to_string(number) + ": expected three numbers n1,n2,n3");
      trace_.push_back(n);
    }
    if (trace_.empty()) throw std::runtime_error(path + ": the trace has no samples");
  }
  void start_trial(int) {}
  mrlc::Vec3 measure(const mrlc::Vec3& f, int k, int j) {
    const auto index = (static_cast<std::size_t>(k) * samples_per_trial_ + static_cast<std::size_t>(j)) % trace_.size();
    return f + trace_[index];
  }

 private:
  std::size_t samples_per_trial_;
  std::vector<mrlc::Vec3> trace_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string trace;
  const auto options = mrlc::component::parse_command_line(
      argc, argv, "force_sensor", "MRLC force sensor replaying a recorded noise trace (CSV n1,n2,n3).",
      [&](CLI::App& app) {
        app.add_option("--trace", trace, "noise trace, CSV with header n1,n2,n3 [N]")->required();
      });
  const mrlc::LoadedConfig loaded = mrlc::component::load_configuration(options);
  try {
    ReplayedNoise noise(trace, loaded.config.task.steps);
    return mrlc::ForceSensorNode<ReplayedNoise>::run(options, loaded.config, std::move(noise));
  } catch (const std::runtime_error& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
