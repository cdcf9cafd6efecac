// mrlc_topic's printing, --filter and rate statistics, without DDS.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rate_stats.h"
#include "value.h"

namespace mrlc::topic_tool {
namespace {

/// A JointState-like sample: scalars, an array, a nested struct, a list of structs.
Value sample() {
  Value v = Value::map();
  v.fields.emplace_back("robot_id", Value::of_uint(0));
  v.fields.emplace_back("step", Value::of_uint(17));
  v.fields.emplace_back("offset", Value::of_int(-3));
  Value position = Value::list();
  for (double x : {0.1, -2.5e-7, 3.0}) position.items.push_back(Value::of_real(x));
  v.fields.emplace_back("position", position);
  Value nested = Value::map();
  nested.fields.emplace_back("role", Value::of_text("pla\"nt"));
  nested.fields.emplace_back("ok", Value::of_bool(true));
  v.fields.emplace_back("status", nested);
  Value profile = Value::list();
  for (int i = 0; i < 2; ++i) {
    Value element = Value::map();
    Value values = Value::list();
    values.items.push_back(Value::of_real(i + 0.5));
    element.fields.emplace_back("value", values);
    profile.items.push_back(element);
  }
  v.fields.emplace_back("m", profile);
  return v;
}

TEST(Value, JsonIsOneLineInDeclarationOrder) {
  EXPECT_EQ(to_json(sample()), R"({"robot_id":0,"step":17,"offset":-3,"position":[0.1,-2.5e-07,3],)"
                               R"("status":{"role":"pla\"nt","ok":true},"m":[{"value":[0.5]},{"value":[1.5]}]})");
}

TEST(Value, YamlBlockWithFlowListsOfScalars) {
  EXPECT_EQ(to_yaml(sample()),
            "robot_id: 0\n"
            "step: 17\n"
            "offset: -3\n"
            "position: [0.1, -2.5e-07, 3]\n"
            "status:\n"
            "  role: \"pla\\\"nt\"\n"
            "  ok: true\n"
            "m:\n"
            "  - value: [0.5]\n"
            "  - value: [1.5]\n");
}

TEST(Value, DoublesReadBackExactly) {
  for (double x : {0.1, 1.0 / 3.0, -0.0, 5e-324, 1.7976931348623157e308, 123456789.125}) {
    EXPECT_EQ(std::strtod(shortest_double(x).c_str(), nullptr), x) << shortest_double(x);
  }
  EXPECT_EQ(shortest_double(-0.0), "-0");
}

TEST(Value, NonFiniteDoubles) {
  Value v = Value::map();
  v.fields.emplace_back("a", Value::of_real(std::numeric_limits<double>::quiet_NaN()));
  v.fields.emplace_back("b", Value::of_real(-std::numeric_limits<double>::infinity()));
  EXPECT_EQ(to_json(v), R"({"a":null,"b":null})");  // JSON has no NaN
  EXPECT_EQ(to_yaml(v), "a: .nan\nb: -.inf\n");
}

TEST(Value, FindDottedPaths) {
  const Value v = sample();
  ASSERT_NE(v.find("step"), nullptr);
  EXPECT_EQ(v.find("step")->uinteger, 17u);
  ASSERT_NE(v.find("position.2"), nullptr);
  EXPECT_EQ(v.find("position.2")->real, 3.0);
  ASSERT_NE(v.find("m.1.value.0"), nullptr);
  EXPECT_EQ(v.find("m.1.value.0")->real, 1.5);
  EXPECT_EQ(v.find("status.role")->text, "pla\"nt");
  EXPECT_EQ(v.find("position.3"), nullptr);
  EXPECT_EQ(v.find("nope"), nullptr);
  EXPECT_EQ(v.find("step.x"), nullptr);
}

TEST(Filter, ParsesFieldEqualsValue) {
  const auto f = parse_filter("status.role=a=b");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->path, "status.role");
  EXPECT_EQ(f->expected, "a=b");
  EXPECT_FALSE(parse_filter("robot"));
  EXPECT_FALSE(parse_filter("=3"));
}

TEST(Filter, ComparesNumbersByValueAndTextExactly) {
  const Value v = sample();
  EXPECT_TRUE(matches(v, *parse_filter("step=17")));
  EXPECT_TRUE(matches(v, *parse_filter("step=17.0")));
  EXPECT_FALSE(matches(v, *parse_filter("step=18")));
  EXPECT_TRUE(matches(v, *parse_filter("offset=-3")));
  EXPECT_TRUE(matches(v, *parse_filter("position.0=0.1")));
  EXPECT_TRUE(matches(v, *parse_filter("position.1=-2.5e-7")));
  EXPECT_FALSE(matches(v, *parse_filter("position.0=0.10000001")));
  EXPECT_TRUE(matches(v, *parse_filter("status.ok=true")));
  EXPECT_FALSE(matches(v, *parse_filter("status.ok=1")));
  EXPECT_TRUE(matches(v, *parse_filter("status.role=pla\"nt")));
  EXPECT_FALSE(matches(v, *parse_filter("status.role=plant")));
  EXPECT_FALSE(matches(v, *parse_filter("step=abc")));
  EXPECT_FALSE(matches(v, *parse_filter("missing=0")));
  EXPECT_FALSE(matches(v, *parse_filter("position=0.1")));  // a list equals no scalar
}

constexpr double kTolerance = 1e-12;

TEST(RateWindow, ConstantRate) {
  RateWindow w(100);
  EXPECT_FALSE(w.stats());
  for (int i = 0; i < 11; ++i) w.add(10.0 + i * 0.01);  // 100 Hz
  const auto s = w.stats();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->samples_total, 11u);
  EXPECT_EQ(s->window, 10u);
  EXPECT_NEAR(s->mean_rate_Hz, 100.0, 1e-9);
  EXPECT_NEAR(s->mean_period_s, 0.01, kTolerance);
  EXPECT_NEAR(s->stddev_period_s, 0.0, 1e-12);
  EXPECT_NEAR(s->min_period_s, 0.01, 1e-12);
  EXPECT_NEAR(s->max_period_s, 0.01, 1e-12);
}

TEST(RateWindow, JitterOfAlternatingPeriods) {
  RateWindow w(1000);
  double t = 0.0;
  w.add(t);
  for (int i = 0; i < 100; ++i) w.add(t += (i % 2 == 0 ? 0.009 : 0.011));  // mean 10 ms, +-1 ms
  const auto s = w.stats();
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->mean_period_s, 0.010, kTolerance);
  EXPECT_NEAR(s->stddev_period_s, 0.001, kTolerance);
  EXPECT_NEAR(s->min_period_s, 0.009, kTolerance);
  EXPECT_NEAR(s->max_period_s, 0.011, kTolerance);
}

TEST(RateWindow, KeepsOnlyTheLastPeriods) {
  RateWindow w(5);
  double t = 0.0;
  w.add(t);
  for (int i = 0; i < 10; ++i) w.add(t += 1.0);  // slow first ...
  for (int i = 0; i < 5; ++i) w.add(t += 0.5);   // ... then 2 Hz: the window forgot the 1 Hz
  const auto s = w.stats();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->samples_total, 16u);
  EXPECT_EQ(s->window, 5u);
  EXPECT_NEAR(s->mean_rate_Hz, 2.0, 1e-12);
  EXPECT_NEAR(s->max_period_s, 0.5, 1e-12);
}

}  // namespace
}  // namespace mrlc::topic_tool
