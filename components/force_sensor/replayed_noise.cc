// replayed_noise.cc -- see replayed_noise.h.
#include "replayed_noise.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mrlc::force_replay {

ReplayedNoise::ReplayedNoise(const std::string& path, int steps) : samples_per_trial_(steps + 1) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the noise trace");
  std::string line;
  if (!std::getline(in, line) || line.rfind("n1,n2,n3", 0) != 0)
    throw std::runtime_error(path + ":1: expected the header n1,n2,n3");
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    Vec3 n;
    char comma = 0;
    if (!(fields >> n[0] >> comma >> n[1] >> comma >> n[2]) || !n.allFinite())
      throw std::runtime_error(path + ":" + std::to_string(number) + ": expected three numbers n1,n2,n3");
    trace_.push_back(n);
  }
  if (trace_.empty()) throw std::runtime_error(path + ": the trace has no samples");
}

Vec3 ReplayedNoise::measure(const Vec3& f, int k, int j) const {
  const auto index = (static_cast<std::size_t>(k) * samples_per_trial_ + static_cast<std::size_t>(j)) % trace_.size();
  return f + trace_[index];
}

}  // namespace mrlc::force_replay
