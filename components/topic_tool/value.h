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

/// One line of JSON. Doubles in the shortest form that reads back to the same value; NaN and infinities,
/// which JSON cannot hold, become null.
std::string to_json(const Value& value);

/// A YAML block mapping (one line per scalar member; lists of scalars in flow style), without the document
/// marker. Doubles as in to_json; NaN and infinities as .nan, .inf, -.inf.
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

/// The shortest decimal text that reads back to exactly `v` (e.g. 0.1, 1e-300, -0).
std::string shortest_double(double v);

}  // namespace mrlc::topic_tool
