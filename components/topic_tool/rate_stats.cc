#include "rate_stats.h"

#include <algorithm>
#include <cmath>

namespace mrlc::topic_tool {

RateWindow::RateWindow(std::size_t window_periods) : capacity_(std::max<std::size_t>(window_periods, 1)) {}

void RateWindow::add(double t_s) {
  ++samples_total_;
  if (last_arrival_s_) {
    periods_s_.push_back(t_s - *last_arrival_s_);
    if (periods_s_.size() > capacity_) periods_s_.pop_front();
  }
  last_arrival_s_ = t_s;
}

std::optional<RateStats> RateWindow::stats() const {
  if (periods_s_.empty()) return std::nullopt;
  RateStats s;
  s.samples_total = samples_total_;
  s.window = periods_s_.size();
  double sum = 0.0;
  s.min_period_s = periods_s_.front();
  s.max_period_s = periods_s_.front();
  for (const double p : periods_s_) {
    sum += p;
    s.min_period_s = std::min(s.min_period_s, p);
    s.max_period_s = std::max(s.max_period_s, p);
  }
  const double n = static_cast<double>(periods_s_.size());
  s.mean_period_s = sum / n;
  double squares = 0.0;  // second pass: no cancellation for periods far below their mean's magnitude
  for (const double p : periods_s_) squares += (p - s.mean_period_s) * (p - s.mean_period_s);
  s.stddev_period_s = std::sqrt(squares / n);
  s.mean_rate_Hz = s.mean_period_s > 0.0 ? 1.0 / s.mean_period_s : 0.0;
  return s;
}

}  // namespace mrlc::topic_tool
