// A decoded sample as a plain tree (no DDS types), and its text forms: YAML documents and JSON lines.
//
// mrlc_topic turns every DynamicData sample into a Value first, so the printing, the --filter lookup and
// their tests need no DDS participant. Struct members keep their declaration order.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mrlc::topic_tool {

struct Value {
  enum class Kind { Null, Bool, Int, UInt, Real, Text, List, Map };

  Kind kind = Kind::Null;
  bool boolean = false;
  std::int64_t integer = 0;
  std::uint64_t uinteger = 0;
  double real = 0.0;
  std::string text;                                   // strings, chars and enum labels
  std::vector<Value> items;                           // List: arrays and sequences
  std::vector<std::pair<std::string, Value>> fields;  // Map: struct members, in order

  static Value of_bool(bool v);
  static Value of_int(std::int64_t v);
  static Value of_uint(std::uint64_t v);
  static Value of_real(double v);
  static Value of_text(std::string v);
  static Value list();
  static Value map();

  /// Member `name` of a Map (nullptr if absent or not a Map).
  const Value* member(std::string_view name) const;
  /// A dotted path: struct members by name, list items by index ("x.3", "m.0.value.1").
  const Value* find(std::string_view dotted_path) const;
};

/// One line of JSON, written by nlohmann-json: strings escaped as JSON needs (quotes, backslashes, control
/// characters; bytes that are not UTF-8 become U+FFFD), integers exact, doubles as double_text (3.0, -0.0,
/// 1e-300). NaN and infinities, which JSON cannot hold, become null.
std::string to_json(const Value& value);

/// A YAML block mapping written by yaml-cpp's emitter, without the document marker: one line per scalar
/// member, lists of scalars and empty structs in flow style ([1, 2], {}), a list of structs as "- a: 1"
/// blocks. Text is double-quoted (a text "true" stays a string); doubles as double_text, NaN and
/// infinities as .nan, .inf, -.inf; null as null.
std::string to_yaml(const Value& value);

/// --filter FIELD=VALUE: a field path (see Value::find) and the text it must equal.
struct Filter {
  std::string path;
  std::string expected;
};

/// Parses "FIELD=VALUE"; nullopt when there is no '=' or an empty field.
std::optional<Filter> parse_filter(std::string_view text);

/// True when the field exists and equals the expected text: numbers compare by value ("0" matches 0.0,
/// "1e-3" matches 0.001), booleans as true/false, text (and enum labels) exactly.
bool matches(const Value& sample, const Filter& filter);

/// A finite double as nlohmann-json writes it: text that reads back to exactly `v` (shortest in nearly every
/// case; integral values keep ".0", so a double reads back as a double: 3.0, -0.0, 1e-300,
/// 1.7976931348623157e+308). NaN and infinities as YAML writes them: .nan, .inf, -.inf.
std::string double_text(double v);

}  // namespace mrlc::topic_tool
