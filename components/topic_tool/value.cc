#include "value.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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

std::string shortest_double(double v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

namespace {

void append_json_string(std::string& out, std::string_view text) {
  out += '"';
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += escaped;
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

bool is_scalar(const Value& v) { return v.kind != Value::Kind::List && v.kind != Value::Kind::Map; }

/// Scalars are written the same in JSON and YAML except for non-finite doubles.
void append_scalar(std::string& out, const Value& v, bool yaml) {
  switch (v.kind) {
    case Value::Kind::Null:
      out += "null";
      break;
    case Value::Kind::Bool:
      out += v.boolean ? "true" : "false";
      break;
    case Value::Kind::Int:
      out += std::to_string(v.integer);
      break;
    case Value::Kind::UInt:
      out += std::to_string(v.uinteger);
      break;
    case Value::Kind::Real:
      if (std::isfinite(v.real)) {
        out += shortest_double(v.real);
      } else if (!yaml) {
        out += "null";
      } else {
        out += std::isnan(v.real) ? ".nan" : (v.real > 0 ? ".inf" : "-.inf");
      }
      break;
    case Value::Kind::Text:
      append_json_string(out, v.text);
      break;  // a double-quoted YAML scalar too
    case Value::Kind::List:
    case Value::Kind::Map:
      break;
  }
}

void append_json(std::string& out, const Value& v) {
  if (v.kind == Value::Kind::List) {
    out += '[';
    for (std::size_t i = 0; i < v.items.size(); ++i) {
      if (i != 0) out += ',';
      append_json(out, v.items[i]);
    }
    out += ']';
  } else if (v.kind == Value::Kind::Map) {
    out += '{';
    for (std::size_t i = 0; i < v.fields.size(); ++i) {
      if (i != 0) out += ',';
      append_json_string(out, v.fields[i].first);
      out += ':';
      append_json(out, v.fields[i].second);
    }
    out += '}';
  } else {
    append_scalar(out, v, false);
  }
}

bool all_scalars(const Value& list) {
  for (const Value& item : list.items) {
    if (!is_scalar(item)) return false;
  }
  return true;
}

void append_flow_list(std::string& out, const Value& list) {
  out += '[';
  for (std::size_t i = 0; i < list.items.size(); ++i) {
    if (i != 0) out += ", ";
    append_scalar(out, list.items[i], true);
  }
  out += ']';
}

void append_yaml_block(std::string& out, const Value& v, int indent);

/// The text after "key:" or "- ": a scalar or flow list on the same line, a block on the next lines.
void append_yaml_after_key(std::string& out, const Value& v, int indent) {
  if (is_scalar(v)) {
    out += ' ';
    append_scalar(out, v, true);
    out += '\n';
  } else if ((v.kind == Value::Kind::List && all_scalars(v)) || (v.kind == Value::Kind::Map && v.fields.empty())) {
    out += ' ';
    if (v.kind == Value::Kind::List) {
      append_flow_list(out, v);
    } else {
      out += "{}";
    }
    out += '\n';
  } else {
    out += '\n';
    append_yaml_block(out, v, indent + 2);
  }
}

void append_yaml_block(std::string& out, const Value& v, int indent) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (v.kind == Value::Kind::Map) {
    for (const auto& [key, member] : v.fields) {
      out += pad;
      out += key;
      out += ':';
      append_yaml_after_key(out, member, indent);
    }
  } else if (v.kind == Value::Kind::List) {
    for (const Value& item : v.items) {
      out += pad;
      out += '-';
      if (item.kind == Value::Kind::Map && !item.fields.empty()) {
        // "- first: 1" then the other members aligned under it.
        std::string nested;
        append_yaml_block(nested, item, indent + 2);
        out += ' ';
        out += nested.substr(static_cast<std::size_t>(indent) + 2);
      } else {
        append_yaml_after_key(out, item, indent);
      }
    }
  } else {
    out += pad;
    append_scalar(out, v, true);
    out += '\n';
  }
}

}  // namespace

std::string to_json(const Value& value) {
  std::string out;
  append_json(out, value);
  return out;
}

std::string to_yaml(const Value& value) {
  std::string out;
  append_yaml_block(out, value, 0);
  return out;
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
