// Layered YAML -> validated mrlc::Config (see config_loader.h for the rules).
//
// The files and overrides are first converted into a small tree of our own (Node) in which every value
// remembers the source that gave it, and merged key by key. The tree is then read by Section, which asks
// for each schema key by name, validates it, and remembers which keys it asked for: the keys of the tree
// that nobody asked for are the unknown ones. A missing key is only noted while reading and reported at
// the end, so that a misspelt key is reported as unknown (with a suggestion) rather than as the missing
// key it was meant to be. Reading an empty tree the same way lists the whole schema, which is how the key
// paths of overrides are checked.
#include "mrlc/config_loader.h"
#include "mrlc/closest_match.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "mrlc/reference_model.h"

namespace mrlc {

namespace {

std::string describe_error(const std::string& source, const std::string& key_path, const std::string& reason) {
  return key_path.empty() ? source + ": " + reason : source + ": " + key_path + ": " + reason;
}

}  // namespace

ConfigError::ConfigError(std::string source, std::string key_path, std::string reason)
    : std::runtime_error(describe_error(source, key_path, reason)),
      source_(std::move(source)),
      key_path_(std::move(key_path)),
      reason_(std::move(reason)) {}

namespace {

constexpr const char* kOverrideSource = "--set";

// ---------------------------------------------------------------------------------------------------------
// Small string helpers.

std::string join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i == 0 ? "" : separator) + parts[i];
  return out;
}

std::string child_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string item_path(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// ---------------------------------------------------------------------------------------------------------
// The merged tree.

/// One value of the merged configuration, with the source (file or "--set") that gave it.
struct Node {
  enum class Kind { kNull, kScalar, kSequence, kMap };
  Kind kind = Kind::kNull;
  std::string scalar;   ///< kScalar: the text as written.
  bool plain = true;    ///< kScalar: written without quotes or tag, so it may be a number or a boolean.
  std::vector<Node> items;                            ///< kSequence.
  std::vector<std::pair<std::string, Node>> entries;  ///< kMap, in the order first given.
  std::string source;

  const Node* find(const std::string& key) const {
    for (const auto& entry : entries)
      if (entry.first == key) return &entry.second;
    return nullptr;
  }
  Node* find(const std::string& key) {
    return const_cast<Node*>(static_cast<const Node&>(*this).find(key));
  }
};

Node empty_map(const std::string& source) {
  Node node;
  node.kind = Node::Kind::kMap;
  node.source = source;
  return node;
}

/// How a value is named in a message: "2.5", "the string \"2.5\"", "a map", ...
std::string describe(const Node& node) {
  switch (node.kind) {
    case Node::Kind::kNull: return "nothing (null)";
    case Node::Kind::kScalar: return node.plain ? node.scalar : "the string \"" + node.scalar + "\"";
    case Node::Kind::kSequence: return "a sequence of " + std::to_string(node.items.size());
    case Node::Kind::kMap: return "a map";
  }
  return "?";
}

Node from_yaml(const YAML::Node& yaml, const std::string& source, const std::string& path) {
  Node node;
  node.source = source;
  switch (yaml.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      break;
    case YAML::NodeType::Scalar:
      node.kind = Node::Kind::kScalar;
      node.scalar = yaml.Scalar();
      node.plain = yaml.Tag() == "?";
      break;
    case YAML::NodeType::Sequence:
      node.kind = Node::Kind::kSequence;
      for (std::size_t i = 0; i < yaml.size(); ++i) node.items.push_back(from_yaml(yaml[i], source, item_path(path, i)));
      break;
    case YAML::NodeType::Map:
      node.kind = Node::Kind::kMap;
      for (const auto& entry : yaml) {
        if (!entry.first.IsScalar()) throw ConfigError(source, path, "a key must be a plain name, not a map or sequence");
        const std::string key = entry.first.Scalar();
        const std::string key_path = child_path(path, key);
        if (node.find(key) != nullptr) throw ConfigError(source, key_path, "duplicate key");
        node.entries.emplace_back(key, from_yaml(entry.second, source, key_path));
      }
      break;
  }
  return node;
}

/// Maps merge key by key; anything else in `later` replaces `into` wholesale.
void merge(Node& into, Node later) {
  if (into.kind == Node::Kind::kMap && later.kind == Node::Kind::kMap) {
    for (auto& entry : later.entries) {
      if (Node* existing = into.find(entry.first)) {
        merge(*existing, std::move(entry.second));
      } else {
        into.entries.push_back(std::move(entry));
      }
    }
  } else {
    into = std::move(later);
  }
}

void collect_sources(const Node& node, std::vector<std::string>& sources) {
  if (node.kind == Node::Kind::kMap) {
    for (const auto& entry : node.entries) collect_sources(entry.second, sources);
  } else if (std::find(sources.begin(), sources.end(), node.source) == sources.end()) {
    sources.push_back(node.source);
  }
}

void emit(YAML::Emitter& out, const Node& node) {
  switch (node.kind) {
    case Node::Kind::kNull:
      out << YAML::Null;
      break;
    case Node::Kind::kScalar:
      // The text as written, so that numbers read back bit for bit.
      if (node.plain) {
        out << node.scalar;
      } else {
        out << YAML::DoubleQuoted << node.scalar;
      }
      break;
    case Node::Kind::kSequence: {
      const bool flat = std::all_of(node.items.begin(), node.items.end(),
                                    [](const Node& item) { return item.kind != Node::Kind::kMap && item.kind != Node::Kind::kSequence; });
      if (flat) out << YAML::Flow;
      out << YAML::BeginSeq;
      for (const auto& item : node.items) emit(out, item);
      out << YAML::EndSeq;
      break;
    }
    case Node::Kind::kMap:
      out << YAML::BeginMap;
      for (const auto& entry : node.entries) {
        out << YAML::Key << entry.first << YAML::Value;
        emit(out, entry.second);
      }
      out << YAML::EndMap;
      break;
  }
}

// ---------------------------------------------------------------------------------------------------------
// Parsing the sources.

Node parse_document(const std::string& text, const std::string& file) {
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    const std::string where = e.mark.is_null() ? file
                                               : file + ":" + std::to_string(e.mark.line + 1) + ":" +
                                                     std::to_string(e.mark.column + 1);
    throw ConfigError(where, "", "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file, "", "cannot parse YAML: " + e.msg);
  }
  if (documents.size() > 1) throw ConfigError(file, "", "expected one YAML document, found " + std::to_string(documents.size()));
  if (documents.empty() || documents.front().IsNull()) return empty_map(file);
  Node root = from_yaml(documents.front(), file, "");
  if (root.kind != Node::Kind::kMap) throw ConfigError(file, "", "the top level must be a map of keys, got " + describe(root));
  return root;
}

Node parse_file(const std::string& file) {
  std::error_code error;
  if (!std::filesystem::exists(file, error)) throw ConfigError(file, "", "configuration file not found");
  if (std::filesystem::is_directory(file, error)) throw ConfigError(file, "", "is a directory, not a configuration file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file, "", "cannot open the configuration file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(file, "", "cannot read the configuration file");
  return parse_document(text.str(), file);
}

/// A known key path that an unknown one was probably meant to be: a sibling with a similar name or, when
/// even the parent is unknown, a path of the same depth with a similar spelling; "" if none is close.
std::string suggest_key_path(const std::string& path, const std::vector<std::string>& schema_paths) {
  const auto parent_of = [](const std::string& key_path) {
    const auto dot = key_path.rfind('.');
    return dot == std::string::npos ? std::string() : key_path.substr(0, dot);
  };
  const auto depth_of = [](const std::string& key_path) { return std::count(key_path.begin(), key_path.end(), '.'); };
  const std::string parent = parent_of(path);
  std::vector<std::string> siblings, same_depth;
  for (const auto& known : schema_paths) {
    if (parent_of(known) == parent) siblings.push_back(parent.empty() ? known : known.substr(parent.size() + 1));
    if (depth_of(known) == depth_of(path)) same_depth.push_back(known);
  }
  const std::string sibling = closest_match(parent.empty() ? path : path.substr(parent.size() + 1), siblings);
  if (!sibling.empty()) return child_path(parent, sibling);
  const bool parent_known = parent.empty() || std::find(schema_paths.begin(), schema_paths.end(), parent) != schema_paths.end();
  return parent_known ? "" : closest_match(path, same_depth);
}

/// "key.path=value" as the tree {key: {path: value}}, after checking the path against the schema.
Node parse_override(const std::string& text, const std::vector<std::string>& schema_paths) {
  const auto equals = text.find('=');
  if (equals == std::string::npos)
    throw ConfigError(kOverrideSource, "", "malformed override \"" + text + "\": expected key.path=value");
  const std::string path = trim(text.substr(0, equals));
  std::vector<std::string> keys;
  for (std::size_t begin = 0;;) {
    const auto dot = path.find('.', begin);
    keys.push_back(path.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  if (std::any_of(keys.begin(), keys.end(), [](const std::string& key) { return key.empty(); }))
    throw ConfigError(kOverrideSource, "", "malformed override \"" + text + "\": empty key in the key path \"" + path + "\"");
  if (std::find(schema_paths.begin(), schema_paths.end(), path) == schema_paths.end()) {
    const std::string suggestion = suggest_key_path(path, schema_paths);
    throw ConfigError(kOverrideSource, path, suggestion.empty() ? "unknown key" : "unknown key; did you mean " + suggestion + "?");
  }

  YAML::Node value;
  try {
    value = YAML::Load(text.substr(equals + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError(kOverrideSource, path, "YAML syntax error in the value: " + e.msg);
  }
  Node node = from_yaml(value, kOverrideSource, path);
  for (auto key = keys.rbegin(); key != keys.rend(); ++key) {
    Node parent = empty_map(kOverrideSource);
    parent.entries.emplace_back(*key, std::move(node));
    node = std::move(parent);
  }
  return node;
}

// ---------------------------------------------------------------------------------------------------------
// Value checks.

/// An interval of allowed values; the bounds may be infinite. Every number must also be finite.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_closed = true;
  bool hi_closed = true;

  bool contains(double value) const {
    return (lo_closed ? value >= lo : value > lo) && (hi_closed ? value <= hi : value < hi);
  }
  std::string text() const {
    const bool has_lo = std::isfinite(lo);
    const bool has_hi = std::isfinite(hi);
    if (has_lo && has_hi)
      return std::string("in ") + (lo_closed ? "[" : "(") + format_number(lo) + ", " + format_number(hi) + (hi_closed ? "]" : ")");
    if (has_lo) return (lo_closed ? ">= " : "> ") + format_number(lo);
    if (has_hi) return (hi_closed ? "<= " : "< ") + format_number(hi);
    return "finite";
  }
};

const Range kFinite{};
Range at_least(double lo) { return Range{lo, std::numeric_limits<double>::infinity(), true, true}; }
Range above(double lo) { return Range{lo, std::numeric_limits<double>::infinity(), false, true}; }
Range closed(double lo, double hi) { return Range{lo, hi, true, true}; }
Range open(double lo, double hi) { return Range{lo, hi, false, false}; }
Range closed_open(double lo, double hi) { return Range{lo, hi, true, false}; }

struct IntRange {
  long long lo;
  long long hi = std::numeric_limits<int>::max();

  std::string text() const {
    if (hi == std::numeric_limits<int>::max()) return ">= " + std::to_string(lo);
    return "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
};

/// Strips one leading '+' (which std::from_chars does not take) and returns whether text was all digits
/// after an optional sign.
bool integer_syntax(const std::string& text, bool allow_minus, std::string& digits) {
  digits = text;
  if (!digits.empty() && digits[0] == '+') digits.erase(0, 1);
  const std::size_t start = allow_minus && !digits.empty() && digits[0] == '-' ? 1 : 0;
  return digits.size() > start &&
         std::all_of(digits.begin() + static_cast<std::ptrdiff_t>(start), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// ---------------------------------------------------------------------------------------------------------
// Reading the tree.

/// Shared state of one read of the tree: every key path asked for, and the ones that were missing.
class Reader {
 public:
  void note_known(const std::string& path) { known_.push_back(path); }
  void note_missing(const std::string& path) { missing_.push_back(path); }
  const std::vector<std::string>& known() const { return known_; }
  const std::vector<std::string>& missing() const { return missing_; }

 private:
  std::vector<std::string> known_, missing_;
};

class Section;
using SectionReader = std::function<void(Section&)>;

/// One map of the tree at a key path. Each read asks for one key: an absent key is noted as missing and
/// leaves the output unchanged (the read returns false); a present one is checked, and on any problem a
/// ConfigError names the key path and the source of the value. map may be null: a map that is itself
/// missing, read only to learn the names of its keys.
class Section {
 public:
  Section(Reader& reader, const Node* map, std::string path) : reader_(reader), map_(map), path_(std::move(path)) {}

  bool number(const char* key, double& out, const Range& range) {
    const Node* node = take(key);
    if (node == nullptr) return false;
    const double value = to_number(*node, key, "");
    if (!range.contains(value)) fail(*node, key, "must be " + range.text() + " (got " + node->scalar + ")");
    out = value;
    return true;
  }

  bool vec3(const char* key, Vec3& out, const Range& range) { return vec3(key, out, {range, range, range}); }

  bool vec3(const char* key, Vec3& out, const std::array<Range, 3>& ranges) {
    const Node* node = take(key);
    if (node == nullptr) return false;
    if (node->kind != Node::Kind::kSequence) {
      fail(*node, key, "expected a sequence of 3 numbers, got " +
                           (node->kind == Node::Kind::kScalar ? "the single value " + describe(*node) : describe(*node)));
    }
    if (node->items.size() != 3)
      fail(*node, key, "expected a sequence of 3 numbers, got " + std::to_string(node->items.size()));
    Vec3 value;
    for (int i = 0; i < 3; ++i) {
      const Node& item = node->items[static_cast<std::size_t>(i)];
      const std::string entry = "entry " + std::to_string(i + 1);
      value[i] = to_number(item, key, entry + ": ");
      const Range& range = ranges[static_cast<std::size_t>(i)];
      if (!range.contains(value[i])) fail(item, key, entry + " must be " + range.text() + " (got " + item.scalar + ")");
    }
    out = value;
    return true;
  }

  bool integer(const char* key, int& out, const IntRange& range) {
    const Node* node = take(key);
    if (node == nullptr) return false;
    std::string digits;
    long long value = 0;
    if (node->kind != Node::Kind::kScalar || !node->plain || !integer_syntax(node->scalar, true, digits) ||
        std::from_chars(digits.data(), digits.data() + digits.size(), value).ec != std::errc()) {
      fail(*node, key, "expected an integer, got " + describe(*node));
    }
    if (value < range.lo || value > range.hi) fail(*node, key, "must be " + range.text() + " (got " + node->scalar + ")");
    out = static_cast<int>(value);
    return true;
  }

  bool unsigned64(const char* key, std::uint64_t& out) {
    const Node* node = take(key);
    if (node == nullptr) return false;
    std::string digits;
    std::uint64_t value = 0;
    if (node->kind != Node::Kind::kScalar || !node->plain || !integer_syntax(node->scalar, false, digits) ||
        std::from_chars(digits.data(), digits.data() + digits.size(), value).ec != std::errc()) {
      fail(*node, key, "expected an unsigned 64-bit integer (0 to 18446744073709551615), got " + describe(*node));
    }
    out = value;
    return true;
  }

  bool boolean(const char* key, bool& out) {
    const Node* node = take(key);
    if (node == nullptr) return false;
    const std::string& text = node->scalar;
    const bool scalar = node->kind == Node::Kind::kScalar && node->plain;
    if (scalar && (text == "true" || text == "True" || text == "TRUE")) {
      out = true;
    } else if (scalar && (text == "false" || text == "False" || text == "FALSE")) {
      out = false;
    } else {
      fail(*node, key, "expected true or false, got " + describe(*node));
    }
    return true;
  }

  bool text(const char* key, std::string& out) {
    const Node* node = take(key);
    if (node == nullptr) return false;
    if (node->kind != Node::Kind::kScalar || node->scalar.empty()) fail(*node, key, "expected a non-empty string, got " + describe(*node));
    out = node->scalar;
    return true;
  }

  template <typename Enum>
  bool choice(const char* key, Enum& out, std::initializer_list<std::pair<const char*, Enum>> names) {
    const Node* node = take(key);
    if (node == nullptr) return false;
    std::vector<std::string> allowed;
    for (const auto& name : names) {
      if (node->kind == Node::Kind::kScalar && node->scalar == name.first) {
        out = name.second;
        return true;
      }
      allowed.emplace_back(name.first);
    }
    fail(*node, key, "expected one of " + join(allowed, ", ") + "; got " + describe(*node));
  }

  /// Reads the map at key with read, then refuses its unknown keys.
  void map(const char* key, const SectionReader& read) {
    const Node* node = take(key);
    if (node != nullptr && node->kind != Node::Kind::kMap) fail(*node, key, "expected a map of keys, got " + describe(*node));
    read_map(reader_, node, child_path(path_, key), read);
  }

  /// The sequence at key (checked to be one), or null when absent.
  const Node* sequence(const char* key) {
    const Node* node = take(key);
    if (node != nullptr && node->kind != Node::Kind::kSequence) fail(*node, key, "expected a sequence, got " + describe(*node));
    return node;
  }

  /// Refuses a value that passed its own checks but not a check against another key.
  [[noreturn]] void refuse(const char* key, const std::string& reason) const {
    const Node* node = map_ == nullptr ? nullptr : map_->find(key);
    throw ConfigError(node == nullptr ? "" : node->source, child_path(path_, key), reason);
  }

  static void read_map(Reader& reader, const Node* map, const std::string& path, const SectionReader& read) {
    Section section(reader, map, path);
    read(section);
    section.refuse_unknown_keys();
  }

 private:
  const Node* take(const char* key) {
    asked_.emplace_back(key);
    const std::string path = child_path(path_, key);
    reader_.note_known(path);
    if (map_ == nullptr) return nullptr;  // the whole map is missing, and noted as such.
    const Node* node = map_->find(key);
    if (node == nullptr) reader_.note_missing(path);
    return node;
  }

  void refuse_unknown_keys() const {
    if (map_ == nullptr) return;
    for (const auto& entry : map_->entries) {
      if (std::find(asked_.begin(), asked_.end(), entry.first) != asked_.end()) continue;
      const std::string suggestion = closest_match(entry.first, asked_);
      throw ConfigError(entry.second.source, child_path(path_, entry.first),
                        suggestion.empty() ? "unknown key; the keys here are " + join(asked_, ", ")
                                           : "unknown key; did you mean " + child_path(path_, suggestion) + "?");
    }
  }

  double to_number(const Node& node, const char* key, const std::string& entry) const {
    if (node.kind != Node::Kind::kScalar || !node.plain) fail(node, key, entry + "expected a number, got " + describe(node));
    std::string text = node.scalar;
    if (!text.empty() && text[0] == '+') text.erase(0, 1);
    // YAML's .inf, -.inf, .nan (from_chars reads neither these nor a leading '+').
    if (text == ".inf" || text == ".Inf" || text == ".INF" || text == "-.inf" || text == "-.Inf" || text == "-.INF" ||
        text == ".nan" || text == ".NaN" || text == ".NAN")
      fail(node, key, entry + "expected a finite number, got " + node.scalar);
    double value = 0.0;
    const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
    if (result.ec == std::errc::result_out_of_range) fail(node, key, entry + "expected a finite number, got " + node.scalar);
    if (result.ec != std::errc() || result.ptr != text.data() + text.size() || text.empty())
      fail(node, key, entry + "expected a number, got " + describe(node));
    if (!std::isfinite(value)) fail(node, key, entry + "expected a finite number, got " + node.scalar);
    return value;
  }

  [[noreturn]] void fail(const Node& node, const char* key, const std::string& reason) const {
    throw ConfigError(node.source, child_path(path_, key), reason);
  }

  Reader& reader_;
  const Node* map_;
  std::string path_;
  std::vector<std::string> asked_;
};

// ---------------------------------------------------------------------------------------------------------
// The schema: one function per struct of config.h, in its order.

void read_task(Section& s, TaskConfig& c) {
  s.number("sample_rate_Hz", c.sample_rate_Hz, above(0.0));
  s.integer("control_period_samples", c.control_period_samples, {1});
  s.integer("steps", c.steps, {2, 100000});
  s.number("z1_start_m", c.z1_start_m, kFinite);
  s.number("z1_depth_m", c.z1_depth_m, kFinite);
  s.integer("z1_segment_samples", c.z1_segment_samples, {1});
  s.vec3("theta_start", c.theta_start, kFinite);
  s.vec3("theta_travel", c.theta_travel, kFinite);
  s.integer("theta_segment_samples", c.theta_segment_samples, {1});
}

void read_reference_model(Section& s, ReferenceModelConfig& c) {
  using D = ReferenceModelConfig::Discretisation;
  s.vec3("mass_Mm", c.mass_Mm, above(0.0));
  s.vec3("damping_Cm", c.damping_Cm, at_least(0.0));
  s.vec3("stiffness_Km", c.stiffness_Km, at_least(0.0));
  s.choice("discretisation", c.discretisation, {{"euler", D::kEuler}, {"zoh", D::kZeroOrderHold}});
}

void read_plant(Section& s, PlantConfig& c) {
  s.vec3("link_mass_kg", c.link_mass_kg, above(0.0));
  s.number("link2_length_m", c.link2_length_m, above(0.0));
  s.number("link3_length_m", c.link3_length_m, above(0.0));
  s.vec3("rotor_inertia", c.rotor_inertia, above(0.0));
  s.vec3("viscous_friction", c.viscous_friction, at_least(0.0));
  s.number("gravity_mps2", c.gravity_mps2, at_least(0.0));
  s.number("counterbalance_N", c.counterbalance_N, at_least(0.0));
  s.vec3("drive_gain", c.drive_gain, above(0.0));
  s.vec3("effort_limit", c.effort_limit, above(0.0));
  const bool lower = s.vec3("joint_lower", c.joint_lower, kFinite);
  const bool upper = s.vec3("joint_upper", c.joint_upper, kFinite);
  if (lower && upper) {
    for (int i = 0; i < kJoints; ++i) {
      if (!(c.joint_lower[i] < c.joint_upper[i])) {
        s.refuse("joint_upper", "entry " + std::to_string(i + 1) + " must be > joint_lower (got " +
                                    format_number(c.joint_upper[i]) + " <= " + format_number(c.joint_lower[i]) + ")");
      }
    }
  }
  s.vec3("limit_stiffness", c.limit_stiffness, at_least(0.0));
  s.vec3("limit_damping", c.limit_damping, at_least(0.0));
  s.integer("substeps", c.substeps, {1, 10000});
}

void read_surface(Section& s, SurfaceConfig& c) {
  s.boolean("enabled", c.enabled);
  s.number("height_m", c.height_m, kFinite);
  s.number("height_variation_m", c.height_variation_m, at_least(0.0));
  s.number("stiffness", c.stiffness, at_least(0.0));
  s.number("exponent", c.exponent, closed(1.0, 3.0));
  s.number("damping", c.damping, at_least(0.0));
}

void read_servo(Section& s, ServoConfig& c) {
  s.vec3("kp", c.kp, at_least(0.0));
  s.vec3("kv", c.kv, at_least(0.0));
}

void read_learning(Section& s, LearningConfig& c) {
  using G = LearningConfig::Gain;
  using L = LearningConfig::Law;
  s.choice("law", c.law, {{"model_reference", L::kModelReference}, {"trajectory", L::kTrajectory}, {"none", L::kNone}});
  s.choice("gain", c.gain, {{"constant", G::kConstant}, {"inertia_scaled", G::kInertiaScaled}});
  s.vec3("L1", c.L1, at_least(0.0));
  s.vec3("L2", c.L2, at_least(0.0));
  s.number("rho", c.rho, open(0.0, 10.0));  // (50) needs rho < 2; larger is a design --check flags
  s.number("forgetting_factor_psi", c.forgetting_factor_psi, closed_open(0.0, 1.0));
  s.vec3("bias_m0", c.bias_m0, kFinite);
}

void read_measurement(Section& s, MeasurementConfig& c) {
  using V = MeasurementConfig::Velocity;
  s.boolean("encoder_quantisation", c.encoder_quantisation);
  s.number("joint1_m_per_pulse", c.joint1_m_per_pulse, above(0.0));
  s.vec3("pulses_per_rev", c.pulses_per_rev, {at_least(0.0), at_least(1.0), at_least(1.0)});  // entry 1 unused.
  s.number("quadrature", c.quadrature, at_least(1.0));
  s.vec3("gear_ratio", c.gear_ratio, above(0.0));
  s.choice("velocity", c.velocity, {{"exact", V::kTrue}, {"backward_difference", V::kBackwardDifference}});
}

/// A stage has the key model and exactly the parameters of that model.
void read_force_noise_stage(Section& s, ForceNoiseStage& c) {
  using M = ForceNoiseStage::Model;
  if (!s.choice("model", c.model, {{"uniform", M::kUniform}, {"gaussian", M::kGaussian}, {"quantised", M::kQuantised},
                                   {"bias_drift", M::kBiasDrift}, {"outlier", M::kOutlier}})) {
    return;
  }
  switch (c.model) {
    case M::kUniform: s.number("bound_N", c.bound_N, at_least(0.0)); break;
    case M::kGaussian: s.number("sigma_N", c.sigma_N, at_least(0.0)); break;
    case M::kQuantised: s.number("step_N", c.step_N, at_least(0.0)); break;
    case M::kBiasDrift:
      s.number("bias_N", c.bias_N, kFinite);  // a bias may have either sign
      s.number("drift_N_per_sqrt_s", c.drift_N_per_sqrt_s, at_least(0.0));
      break;
    case M::kOutlier:
      s.number("probability", c.probability, closed(0.0, 1.0));
      s.number("magnitude_N", c.magnitude_N, at_least(0.0));
      break;
  }
}

void read_disturbance(Section& s, DisturbanceConfig& c) {
  s.vec3("fluctuation_bound", c.fluctuation_bound, at_least(0.0));
  s.vec3("initial_position_error", c.initial_position_error, at_least(0.0));
  s.vec3("initial_velocity_error", c.initial_velocity_error, at_least(0.0));
}

void read_analysis(Section& s, AnalysisConfig& c) {
  s.integer("horizon_trials", c.horizon_trials, {1});
  s.number("growth_limit", c.growth_limit, above(1.0));
  s.boolean("lifted_each_trial", c.lifted_each_trial);
}

void read_timing(Section& s, TimingConfig& c) {
  using M = TimingConfig::Mode;
  s.choice("mode", c.mode, {{"lockstep", M::kLockstep}, {"realtime", M::kRealtime}});
  s.number("realtime_rate_Hz", c.realtime_rate_Hz, closed(0.1, 100000.0));
  s.integer("realtime_priority", c.realtime_priority, {0, 99});
  s.boolean("keep_cpus_awake", c.keep_cpus_awake);
}

void read_experiment(Section& s, ExperimentConfig& c) {
  s.integer("trials", c.trials, {1, 1000000});
  s.unsigned64("seed", c.seed);
}

void read_config(Reader& reader, const Node& root, Config& c) {
  Section::read_map(reader, &root, "", [&](Section& s) {
    s.text("robot", c.robot);
    s.map("task", [&](Section& t) { read_task(t, c.task); });
    s.map("reference_model", [&](Section& t) { read_reference_model(t, c.reference_model); });
    s.map("plant", [&](Section& t) { read_plant(t, c.plant); });
    s.map("surface", [&](Section& t) { read_surface(t, c.surface); });
    s.map("servo", [&](Section& t) { read_servo(t, c.servo); });
    s.map("learning", [&](Section& t) { read_learning(t, c.learning); });
    s.map("measurement", [&](Section& t) { read_measurement(t, c.measurement); });
    if (const Node* stages = s.sequence("force_noise")) {
      c.force_noise.assign(stages->items.size(), ForceNoiseStage{});
      for (std::size_t i = 0; i < stages->items.size(); ++i) {
        const Node& item = stages->items[i];
        const std::string path = item_path("force_noise", i);
        if (item.kind != Node::Kind::kMap)
          throw ConfigError(item.source, path, "expected a map with the key model, got " + describe(item));
        Section::read_map(reader, &item, path, [&](Section& t) { read_force_noise_stage(t, c.force_noise[i]); });
      }
    }
    s.map("disturbance", [&](Section& t) { read_disturbance(t, c.disturbance); });
    s.map("analysis", [&](Section& t) { read_analysis(t, c.analysis); });
    s.map("timing", [&](Section& t) { read_timing(t, c.timing); });
    s.map("experiment", [&](Section& t) { read_experiment(t, c.experiment); });
  });
}

/// Every key path of the schema (maps included), learnt by reading an empty tree.
std::vector<std::string> schema_paths() {
  Reader reader;
  Config scratch;
  read_config(reader, empty_map(""), scratch);
  return reader.known();
}

}  // namespace

LoadedConfig load_config(const std::vector<std::string>& files, const std::vector<std::string>& overrides) {
  LoadedConfig loaded;
  Node tree = empty_map("");
  for (const auto& file : files) {
    merge(tree, parse_file(file));
    loaded.sources.push_back(file);
  }
  if (!overrides.empty()) {
    const std::vector<std::string> schema = schema_paths();
    for (const auto& text : overrides) {
      merge(tree, parse_override(text, schema));
      loaded.sources.push_back(std::string(kOverrideSource) + " " + text);
    }
  }

  Reader reader;
  read_config(reader, tree, loaded.config);
  if (!reader.missing().empty()) {
    const auto& missing = reader.missing();
    std::string reason = "missing key";
    if (missing.size() > 1) {
      const std::size_t shown = std::min<std::size_t>(missing.size() - 1, 5);
      reason += "; also missing: " + join(std::vector<std::string>(missing.begin() + 1, missing.begin() + 1 + static_cast<std::ptrdiff_t>(shown)), ", ");
      if (missing.size() - 1 > shown) reason += " and " + std::to_string(missing.size() - 1 - shown) + " more";
    }
    throw ConfigError(files.empty() ? std::string("no configuration file") : join(files, ", "), missing.front(), reason);
  }

  try {
    ReferenceModel::make(loaded.config.reference_model, loaded.config.task.control_period_s());
  } catch (const std::invalid_argument& e) {
    std::vector<std::string> sources;
    collect_sources(*tree.find("reference_model"), sources);
    // In the order the sources were applied.
    std::vector<std::string> ordered;
    std::vector<std::string> order = files;
    order.emplace_back(kOverrideSource);
    for (const auto& source : order)
      if (std::find(sources.begin(), sources.end(), source) != sources.end() &&
          std::find(ordered.begin(), ordered.end(), source) == ordered.end())
        ordered.push_back(source);
    throw ConfigError(join(ordered, ", "), "reference_model", e.what());
  }

  YAML::Emitter out;
  out.SetIndent(2);
  emit(out, tree);
  if (!out.good()) throw ConfigError(join(loaded.sources, ", "), "", "cannot emit the effective configuration: " + out.GetLastError());
  loaded.effective_yaml = std::string(out.c_str()) + "\n";
  return loaded;
}

}  // namespace mrlc
