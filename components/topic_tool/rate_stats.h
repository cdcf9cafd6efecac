// The rate of a topic and its jitter, over a sliding window of inter-arrival periods (mrlc_topic hz).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>

namespace mrlc::topic_tool {

struct RateStats {
  std::uint64_t samples_total = 0;  ///< every arrival since the start
  std::size_t window = 0;           ///< periods the figures below are computed over
  double mean_rate_Hz = 0.0;        ///< 1 / mean period
  double mean_period_s = 0.0;
  double stddev_period_s = 0.0;  ///< population standard deviation
  double min_period_s = 0.0;
  double max_period_s = 0.0;
};

class RateWindow {
 public:
  /// Keeps the last `window_periods` periods (at least 1).
  explicit RateWindow(std::size_t window_periods);

  /// One arrival at time `t_s` (seconds on any clock that does not go backwards between calls).
  void add(double t_s);

  /// Figures over the window; nullopt before the second arrival.
  std::optional<RateStats> stats() const;

 private:
  std::size_t capacity_;
  std::deque<double> periods_s_;
  std::optional<double> last_arrival_s_;
  std::uint64_t samples_total_ = 0;
};

}  // namespace mrlc::topic_tool
