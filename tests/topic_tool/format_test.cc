// mrlc_topic's printing, --filter and rate statistics, without DDS.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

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
  EXPECT_EQ(to_json(sample()), R"({"robot_id":0,"step":17,"offset":-3,"position":[0.1,-2.5e-07,3.0],)"
                               R"("status":{"role":"pla\"nt","ok":true},"m":[{"value":[0.5]},{"value":[1.5]}]})");
}

TEST(Value, YamlBlockWithFlowListsOfScalars) {
  EXPECT_EQ(to_yaml(sample()),
            "robot_id: 0\n"
            "step: 17\n"
            "offset: -3\n"
            "position: [0.1, -2.5e-07, 3.0]\n"
            "status:\n"
            "  role: \"pla\\\"nt\"\n"
            "  ok: true\n"
            "m:\n"
            "  - value: [0.5]\n"
            "  - value: [1.5]\n");
}

TEST(Value, DoublesReadBackExactly) {
  for (double x : {0.1, 1.0 / 3.0, -0.0, 5e-324, 1.7976931348623157e308, 123456789.125, -2.5e-7, 1e21, 3.0}) {
    const std::string text = double_text(x);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), x) << text;
    EXPECT_EQ(std::signbit(std::strtod(text.c_str(), nullptr)), std::signbit(x)) << text;
    // The same text in both forms: JSON and YAML.
    Value v = Value::map();
    v.fields.emplace_back("x", Value::of_real(x));
    EXPECT_EQ(to_json(v), R"({"x":)" + text + "}");
    EXPECT_EQ(to_yaml(v), "x: " + text + "\n");
    // And a JSON and a YAML reader read the double back.
    EXPECT_EQ(nlohmann::json::parse(to_json(v))["x"].get<double>(), x);
    EXPECT_EQ(YAML::Load(to_yaml(v))["x"].as<double>(), x);
  }
  // Shortest, and an integral double keeps its ".0" (it reads back as a double, not an integer).
  EXPECT_EQ(double_text(0.1), "0.1");
  EXPECT_EQ(double_text(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(double_text(-0.0), "-0.0");
  EXPECT_EQ(double_text(3.0), "3.0");
  EXPECT_EQ(double_text(5e-324), "5e-324");
  EXPECT_EQ(double_text(1.7976931348623157e308), "1.7976931348623157e+308");
}

TEST(Value, IntegersAreExact) {
  Value v = Value::map();
  v.fields.emplace_back("max", Value::of_uint(std::numeric_limits<std::uint64_t>::max()));
  v.fields.emplace_back("min", Value::of_int(std::numeric_limits<std::int64_t>::min()));
  EXPECT_EQ(to_json(v), R"({"max":18446744073709551615,"min":-9223372036854775808})");
  EXPECT_EQ(to_yaml(v), "max: 18446744073709551615\nmin: -9223372036854775808\n");
}

TEST(Value, NonFiniteDoubles) {
  Value v = Value::map();
  v.fields.emplace_back("a", Value::of_real(std::numeric_limits<double>::quiet_NaN()));
  v.fields.emplace_back("b", Value::of_real(-std::numeric_limits<double>::infinity()));
  v.fields.emplace_back("c", Value::of_real(std::numeric_limits<double>::infinity()));
  EXPECT_EQ(to_json(v), R"({"a":null,"b":null,"c":null})");  // JSON has no NaN
  EXPECT_EQ(to_yaml(v), "a: .nan\nb: -.inf\nc: .inf\n");
}

TEST(Value, TextIsEscaped) {
  Value v = Value::map();
  v.fields.emplace_back("t", Value::of_text("a\"b\\c\nd\te\x01"));
  v.fields.emplace_back("bad", Value::of_text("x\xff"));  // not UTF-8 (a char8 of 0xff)
  v.fields.emplace_back("yes", Value::of_text("true"));
  EXPECT_EQ(to_json(v), R"({"t":"a\"b\\c\nd\te\u0001","bad":"x)"
                        "\xef\xbf\xbd"  // U+FFFD
                        R"(","yes":"true"})");
  const std::string yaml = to_yaml(v);
  EXPECT_NE(yaml.find(R"(t: "a\"b\\c\nd\te\x01")"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("yes: \"true\"\n"), std::string::npos) << yaml;  // a string, not a boolean
  const YAML::Node read = YAML::Load(yaml);
  EXPECT_EQ(read["t"].as<std::string>(), "a\"b\\c\nd\te\x01");
  EXPECT_EQ(read["yes"].as<std::string>(), "true");
  EXPECT_EQ(nlohmann::json::parse(to_json(v))["t"].get<std::string>(), "a\"b\\c\nd\te\x01");
}

TEST(Value, EmptyAndNestedContainers) {
  Value v = Value::map();
  v.fields.emplace_back("none", Value::map());
  v.fields.emplace_back("nothing", Value::list());
  Value nested = Value::list();
  Value inner = Value::list();
  inner.items.push_back(Value::of_uint(1));
  nested.items.push_back(inner);
  v.fields.emplace_back("nested", nested);
  v.fields.emplace_back("null", Value{});  // a key YAML would read as null unquoted
  EXPECT_EQ(to_json(v), R"({"none":{},"nothing":[],"nested":[[1]],"null":null})");
  EXPECT_EQ(to_yaml(v), "none: {}\nnothing: []\nnested:\n  - [1]\n\"null\": null\n");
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
