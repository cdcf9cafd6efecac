#include "rtt_report.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mrlc::bench {

double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) {
    return 0.0;
  }
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

RttStats rtt_stats(std::vector<double> v) {
  RttStats s;
  std::sort(v.begin(), v.end());
  s.n = v.size();
  if (v.empty()) {
    return s;
  }
  s.min = v.front();
  s.max = v.back();
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  s.p50 = percentile(v, 50);
  s.p90 = percentile(v, 90);
  s.p99 = percentile(v, 99);
  s.p999 = percentile(v, 99.9);
  return s;
}

nlohmann::ordered_json report_json(const PingReport& r) {
  nlohmann::ordered_json rtt;
  rtt["median"] = r.rtt.p50;
  rtt["p90"] = r.rtt.p90;
  rtt["p99"] = r.rtt.p99;
  rtt["p999"] = r.rtt.p999;
  rtt["min"] = r.rtt.min;
  rtt["max"] = r.rtt.max;
  rtt["mean"] = r.rtt.mean;
  nlohmann::ordered_json out;
  out["profile"] = r.profile;
  out["type"] = r.type;
  out["transport"] = r.transport;
  out["data_sharing"] = r.data_sharing;
  out["secured"] = r.secured;
  out["samples"] = r.rtt.n;
  out["lost"] = r.lost;
  out["interval_us"] = r.interval_us;
  out["over_interval"] = r.interval_us > 0 ? r.over_interval : 0;
  out["rtt_us"] = std::move(rtt);
  return out;
}

}  // namespace mrlc::bench
