// dds_pingpong's round-trip statistics and its --json report, apart from DDS (tests/dds/rtt_report_test.cc).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mrlc::bench {

/// Round-trip times in us: nearest-rank percentiles, min, max, mean (all 0 without a sample).
struct RttStats {
  std::size_t n = 0;
  double min = 0, p50 = 0, p90 = 0, p99 = 0, p999 = 0, max = 0, mean = 0;
};

/// Nearest-rank percentile p (0-100) of sorted values; 0 when there is none.
double percentile(const std::vector<double>& sorted, double p);

RttStats rtt_stats(std::vector<double> rtt_us);

/// What ping measured, as the report names it.
struct PingReport {
  std::string profile, type, transport, data_sharing;
  bool secured = false;
  RttStats rtt;
  std::uint64_t lost = 0;
  std::uint32_t interval_us = 0;
  std::uint64_t over_interval = 0;  ///< reported only when paced (interval_us > 0), else 0
};

/// The --json report: {"profile", "type", "transport", "data_sharing", "secured", "samples", "lost",
/// "interval_us", "over_interval", "rtt_us": {"median", "p90", "p99", "p999", "min", "max", "mean"}}, in
/// that order (deploy/bench reads it with jq). Strings escaped and doubles written so that they read back
/// exactly, by nlohmann-json.
nlohmann::ordered_json report_json(const PingReport& report);

}  // namespace mrlc::bench
