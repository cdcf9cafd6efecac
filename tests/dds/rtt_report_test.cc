// dds_pingpong's statistics and --json report (components/dds/bench/rtt_report.h), without DDS.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rtt_report.h"

namespace mrlc::bench {
namespace {

TEST(RttStats, NearestRankPercentiles) {
  std::vector<double> rtt;
  for (int i = 1000; i >= 1; --i) rtt.push_back(i);  // 1..1000 us, unsorted
  const RttStats s = rtt_stats(rtt);
  EXPECT_EQ(s.n, 1000u);
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 1000.0);
  EXPECT_EQ(s.p50, 500.0);
  EXPECT_EQ(s.p90, 900.0);
  EXPECT_EQ(s.p99, 990.0);
  EXPECT_GE(s.p999, 999.0);  // 99.9 / 100 * 1000 is 999.0000000000001 in doubles: rank 1000
  EXPECT_EQ(s.mean, 500.5);
  EXPECT_EQ(percentile({7.0}, 0), 7.0);
  EXPECT_EQ(percentile({}, 50), 0.0);
  EXPECT_EQ(rtt_stats({}).n, 0u);
}

PingReport report() {
  PingReport r;
  r.profile = "lock\"step";  // escaped, not cut
  r.type = "ping";
  r.transport = "udp";
  r.data_sharing = "profile";
  r.secured = true;
  r.rtt = rtt_stats({85.123456789012345, 1.0 / 3.0, 100.0});
  r.lost = 2;
  r.interval_us = 1000;
  r.over_interval = 5;
  return r;
}

TEST(PingReport, MembersInOrderAndDoublesExact) {
  const PingReport r = report();
  const std::string text = report_json(r).dump(2);
  const auto read = nlohmann::json::parse(text);  // what jq reads
  EXPECT_EQ(read["profile"], "lock\"step");
  EXPECT_EQ(read["secured"], true);
  EXPECT_EQ(read["samples"], 3);
  EXPECT_EQ(read["lost"], 2);
  EXPECT_EQ(read["interval_us"], 1000);
  EXPECT_EQ(read["over_interval"], 5);
  // Exact, where a stream's default 6 digits wrote 85.1235 and 0.333333.
  EXPECT_EQ(read["rtt_us"]["median"].get<double>(), 85.123456789012345);
  EXPECT_EQ(read["rtt_us"]["min"].get<double>(), 1.0 / 3.0);
  EXPECT_EQ(read["rtt_us"]["mean"].get<double>(), r.rtt.mean);
  const nlohmann::ordered_json json = report_json(r);
  std::vector<std::string> keys, rtt_keys;
  for (const auto& item : json.items()) keys.push_back(item.key());
  for (const auto& item : json["rtt_us"].items()) rtt_keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"profile", "type", "transport", "data_sharing", "secured", "samples",
                                            "lost", "interval_us", "over_interval", "rtt_us"}));
  EXPECT_EQ(rtt_keys, (std::vector<std::string>{"median", "p90", "p99", "p999", "min", "max", "mean"}));
}

TEST(PingReport, NotPacedReportsNoOverInterval) {
  PingReport r = report();
  r.interval_us = 0;
  EXPECT_EQ(report_json(r)["over_interval"], 0);
  EXPECT_EQ(report_json(r)["secured"], true);
  r.secured = false;
  EXPECT_EQ(report_json(r)["secured"], false);
}

}  // namespace
}  // namespace mrlc::bench
