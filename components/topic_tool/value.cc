#include "value.h"

#include <charconv>
#include <cmath>
#include <cstdlib>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

namespace mrlc::topic_tool {

Value Value::of_bool(bool v) {
  Value out;
  out.kind = Kind::Bool;
  out.boolean = v;
  return out;
}
Value Value::of_int(std::int64_t v) {
  Value out;
  out.kind = Kind::Int;
  out.integer = v;
  return out;
}
Value Value::of_uint(std::uint64_t v) {
  Value out;
  out.kind = Kind::UInt;
  out.uinteger = v;
  return out;
}
Value Value::of_real(double v) {
  Value out;
  out.kind = Kind::Real;
  out.real = v;
  return out;
}
Value Value::of_text(std::string v) {
  Value out;
  out.kind = Kind::Text;
  out.text = std::move(v);
  return out;
}
Value Value::list() {
  Value out;
  out.kind = Kind::List;
  return out;
}
Value Value::map() {
  Value out;
  out.kind = Kind::Map;
  return out;
}

const Value* Value::member(std::string_view name) const {
  if (kind != Kind::Map) return nullptr;
  for (const auto& [key, value] : fields) {
    if (key == name) return &value;
  }
  return nullptr;
}

const Value* Value::find(std::string_view dotted_path) const {
  const Value* current = this;
  while (current != nullptr && !dotted_path.empty()) {
    const std::size_t dot = dotted_path.find('.');
    const std::string_view head = dotted_path.substr(0, dot);
    dotted_path = dot == std::string_view::npos ? std::string_view{} : dotted_path.substr(dot + 1);
    if (current->kind == Kind::List) {
      std::size_t index = 0;
      const auto [end, error] = std::from_chars(head.data(), head.data() + head.size(), index);
      if (error != std::errc{} || end != head.data() + head.size() || index >= current->items.size()) return nullptr;
      current = &current->items[index];
    } else {
      current = current->member(head);
    }
  }
  return current;
}

std::string double_text(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return nlohmann::json(v).dump();
}

namespace {

nlohmann::ordered_json json_of(const Value& v) {
  switch (v.kind) {
    case Value::Kind::Null:
      return nullptr;
    case Value::Kind::Bool:
      return v.boolean;
    case Value::Kind::Int:
      return v.integer;
    case Value::Kind::UInt:
      return v.uinteger;
    case Value::Kind::Real:
      return v.real;  // dump() writes NaN and infinities as null
    case Value::Kind::Text:
      return v.text;
    case Value::Kind::List: {
      nlohmann::ordered_json list = nlohmann::ordered_json::array();
      for (const Value& item : v.items) list.push_back(json_of(item));
      return list;
    }
    case Value::Kind::Map: {
      nlohmann::ordered_json map = nlohmann::ordered_json::object();
      for (const auto& [key, member] : v.fields) map[key] = json_of(member);
      return map;
    }
  }
  return nullptr;
}

bool is_scalar(const Value& v) { return v.kind != Value::Kind::List && v.kind != Value::Kind::Map; }

bool all_scalars(const Value& list) {
  for (const Value& item : list.items) {
    if (!is_scalar(item)) return false;
  }
  return true;
}

void emit_yaml(YAML::Emitter& out, const Value& v) {
  switch (v.kind) {
    case Value::Kind::Null:
      out << YAML::Null;
      break;
    case Value::Kind::Bool:
      out << v.boolean;
      break;
    case Value::Kind::Int:
      out << v.integer;
      break;
    case Value::Kind::UInt:
      out << v.uinteger;
      break;
    case Value::Kind::Real:
      out << double_text(v.real);  // a plain scalar: yaml-cpp's own doubles are 17 digits (0.10000000000000001)
      break;
    case Value::Kind::Text:
      out << YAML::DoubleQuoted << v.text;  // quoted: a text "true" or "3" stays a string
      break;
    case Value::Kind::List:
      if (all_scalars(v)) out << YAML::Flow;
      out << YAML::BeginSeq;
      for (const Value& item : v.items) emit_yaml(out, item);
      out << YAML::EndSeq;
      break;
    case Value::Kind::Map:
      if (v.fields.empty()) out << YAML::Flow;
      out << YAML::BeginMap;
      for (const auto& [key, member] : v.fields) {
        out << YAML::Key << key << YAML::Value;
        emit_yaml(out, member);
      }
      out << YAML::EndMap;
      break;
  }
}

}  // namespace

std::string to_json(const Value& value) {
  return json_of(value).dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

std::string to_yaml(const Value& value) {
  YAML::Emitter out;
  out.SetNullFormat(YAML::LowerNull);
  emit_yaml(out, value);
  return std::string(out.c_str()) + "\n";
}

std::optional<Filter> parse_filter(std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) return std::nullopt;
  return Filter{std::string(text.substr(0, eq)), std::string(text.substr(eq + 1))};
}

namespace {

std::optional<double> parse_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

}  // namespace

bool matches(const Value& sample, const Filter& filter) {
  const Value* field = sample.find(filter.path);
  if (field == nullptr) return false;
  switch (field->kind) {
    case Value::Kind::Int: {
      std::int64_t expected = 0;
      const auto [end, error] =
          std::from_chars(filter.expected.data(), filter.expected.data() + filter.expected.size(), expected);
      if (error == std::errc{} && end == filter.expected.data() + filter.expected.size())
        return field->integer == expected;
      const auto number = parse_number(filter.expected);
      return number && static_cast<double>(field->integer) == *number;
    }
    case Value::Kind::UInt: {
      std::uint64_t expected = 0;
      const auto [end, error] =
          std::from_chars(filter.expected.data(), filter.expected.data() + filter.expected.size(), expected);
      if (error == std::errc{} && end == filter.expected.data() + filter.expected.size())
        return field->uinteger == expected;
      const auto number = parse_number(filter.expected);
      return number && static_cast<double>(field->uinteger) == *number;
    }
    case Value::Kind::Real: {
      const auto number = parse_number(filter.expected);
      return number && field->real == *number;
    }
    case Value::Kind::Bool:
      return filter.expected == (field->boolean ? "true" : "false");
    case Value::Kind::Text:
      return field->text == filter.expected;
    case Value::Kind::Null:
    case Value::Kind::List:
    case Value::Kind::Map:
      return false;
  }
  return false;
}

}  // namespace mrlc::topic_tool
