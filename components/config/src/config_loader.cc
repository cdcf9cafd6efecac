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
#include "mrlc/data_files.h"

#include <yaml-cpp/eventhandler.h>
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
#include "mrlc/scara.h"

namespace mrlc {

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

std::string item_path(const std::string& path, std::size_t index) { return path + "[" + std::to_string(index) + "]"; }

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
  std::string scalar;       ///< kScalar: the text as written.
  bool plain = true;        ///< kScalar: written without quotes or tag, so it may be a number or a boolean.
  std::vector<Node> items;  ///< kSequence.
  std::vector<std::pair<std::string, Node>> entries;  ///< kMap, in the order first given.
  std::string source;

  const Node* find(const std::string& key) const {
    for (const auto& entry : entries)
      if (entry.first == key) return &entry.second;
    return nullptr;
  }
  Node* find(const std::string& key) { return const_cast<Node*>(static_cast<const Node&>(*this).find(key)); }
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
    case Node::Kind::kNull:
      return "nothing (null)";
    case Node::Kind::kScalar:
      return node.plain ? node.scalar : "the string \"" + node.scalar + "\"";
    case Node::Kind::kSequence:
      return "a sequence of " + std::to_string(node.items.size());
    case Node::Kind::kMap:
      return "a map";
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
      for (std::size_t i = 0; i < yaml.size(); ++i)
        node.items.push_back(from_yaml(yaml[i], source, item_path(path, i)));
      break;
    case YAML::NodeType::Map:
      node.kind = Node::Kind::kMap;
      for (const auto& entry : yaml) {
        if (!entry.first.IsScalar())
          throw ConfigError(source, path, "a key must be a plain name, not a map or sequence");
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
      const bool flat = std::all_of(node.items.begin(), node.items.end(), [](const Node& item) {
        return item.kind != Node::Kind::kMap && item.kind != Node::Kind::kSequence;
      });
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
//
// YAML::Load builds the whole tree of a document before anything can look at it, and our own tree then
// expands every alias into a copy: ten lines of nested anchors and aliases ("billion laughs") would grow
// into billions of nodes. So each text is first read through yaml-cpp's event parser, which builds
// nothing, and refused at the first anchor or alias (a configuration has no use for them) or when it
// exceeds the bounds below; only a text that passed is loaded. The bounds are far above any real
// configuration (config/seiko_tt3000.yaml: 8 KB, ~130 nodes, depth 3).

constexpr std::size_t kMaxFileBytes = 1 << 20;  ///< 1 MiB per configuration file.
constexpr std::size_t kMaxNodes = 10000;        ///< scalars, sequences and maps per document.
constexpr int kMaxDepth = 32;                   ///< nesting of sequences and maps.

/// "file:line:column" of a file; an override ("--set", key_path given) is one short line: its source alone.
std::string mark_text(const std::string& source, const std::string& key_path, const YAML::Mark& mark) {
  if (!key_path.empty() || mark.is_null()) return source;
  return source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

/// Counts the events of one document and throws ConfigError at an anchor, an alias, or a bound exceeded.
class BoundedScan : public YAML::EventHandler {
 public:
  BoundedScan(std::string source, std::string key_path) : source_(std::move(source)), key_path_(std::move(key_path)) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { node(mark, anchor); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    refuse(mark, "YAML aliases (*name) are not allowed in a configuration; write the value out");
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    node(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { --depth_; }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { --depth_; }
  void OnAnchor(const YAML::Mark& mark, const std::string& name) override {
    refuse(mark, "YAML anchors (&" + name + ") and aliases are not allowed in a configuration; write the value out");
  }

 private:
  void node(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor)
      refuse(mark, "YAML anchors and aliases are not allowed in a configuration; write the value out");
    if (++nodes_ > kMaxNodes)
      refuse(mark, "more than " + std::to_string(kMaxNodes) + " YAML nodes; a configuration has a few hundred");
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    node(mark, anchor);
    if (++depth_ > kMaxDepth)
      refuse(mark, "sequences and maps nested more than " + std::to_string(kMaxDepth) + " deep");
  }
  [[noreturn]] void refuse(const YAML::Mark& mark, const std::string& reason) const {
    throw ConfigError(mark_text(source_, key_path_, mark), key_path_, reason);
  }

  std::string source_, key_path_;
  std::size_t nodes_ = 0;
  int depth_ = 0;
};

/// The documents of text, after the bounded scan. source names the text in messages ("file" or "--set");
/// key_path is the key an override sets ("" for a file).
std::vector<YAML::Node> load_bounded(const std::string& text, const std::string& source, const std::string& key_path) {
  const std::string what = key_path.empty() ? "YAML syntax error: " : "YAML syntax error in the value: ";
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    for (int documents = 0;; ++documents) {
      BoundedScan scan(source, key_path);
      if (!parser.HandleNextDocument(scan)) break;
      if (documents >= 1) throw ConfigError(source, key_path, "expected one YAML document, found more");
    }
    return YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(mark_text(source, key_path, e.mark), key_path, what + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source, key_path, "cannot parse YAML: " + e.msg);
  }
}

Node parse_document(const std::string& text, const std::string& file) {
  const std::vector<YAML::Node> documents = load_bounded(text, file, "");
  if (documents.size() > 1)
    throw ConfigError(file, "", "expected one YAML document, found " + std::to_string(documents.size()));
  if (documents.empty() || documents.front().IsNull()) return empty_map(file);
  Node root = from_yaml(documents.front(), file, "");
  if (root.kind != Node::Kind::kMap)
    throw ConfigError(file, "", "the top level must be a map of keys, got " + describe(root));
  return root;
}

Node parse_file(const std::string& file) {
  std::error_code error;
  if (!std::filesystem::exists(file, error)) throw ConfigError(file, "", "configuration file not found");
  if (std::filesystem::is_directory(file, error))
    throw ConfigError(file, "", "is a directory, not a configuration file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file, "", "cannot open the configuration file for reading");
  // At most one byte more than allowed, so that neither a huge file nor an endless one (a FIFO,
  // /dev/zero) is read whole.
  std::string text(kMaxFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw ConfigError(file, "", "cannot read the configuration file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxFileBytes)
    throw ConfigError(file, "",
                      "larger than " + std::to_string(kMaxFileBytes / 1024) + " KiB; a configuration is a few KiB");
  return parse_document(text, file);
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
  const bool parent_known =
      parent.empty() || std::find(schema_paths.begin(), schema_paths.end(), parent) != schema_paths.end();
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
    throw ConfigError(kOverrideSource, "",
                      "malformed override \"" + text + "\": empty key in the key path \"" + path + "\"");
  if (std::find(schema_paths.begin(), schema_paths.end(), path) == schema_paths.end()) {
    const std::string suggestion = suggest_key_path(path, schema_paths);
    throw ConfigError(kOverrideSource, path,
                      suggestion.empty() ? "unknown key" : "unknown key; did you mean " + suggestion + "?");
  }

  const std::string value_text = text.substr(equals + 1);
  if (value_text.size() > kMaxFileBytes)
    throw ConfigError(kOverrideSource, path,
                      "the value is longer than " + std::to_string(kMaxFileBytes / 1024) + " KiB");
  const std::vector<YAML::Node> documents = load_bounded(value_text, kOverrideSource, path);
  if (documents.size() > 1)
    throw ConfigError(kOverrideSource, path, "expected one YAML value, found " + std::to_string(documents.size()));
  Node node = documents.empty() ? Node{} : from_yaml(documents.front(), kOverrideSource, path);
  node.source = kOverrideSource;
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
      return std::string("in ") + (lo_closed ? "[" : "(") + format_number(lo) + ", " + format_number(hi) +
             (hi_closed ? "]" : ")");
    if (has_lo) return (lo_closed ? ">= " : "> ") + format_number(lo);
    if (has_hi) return (hi_closed ? "<= " : "< ") + format_number(hi);
    return "finite";
  }
};

Range closed(double lo, double hi) { return Range{lo, hi, true, true}; }
Range open(double lo, double hi) { return Range{lo, hi, false, false}; }
Range closed_open(double lo, double hi) { return Range{lo, hi, true, false}; }
Range left_open(double lo, double hi) { return Range{lo, hi, false, true}; }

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
  return digits.size() > start && std::all_of(digits.begin() + static_cast<std::ptrdiff_t>(start), digits.end(),
                                              [](char c) { return c >= '0' && c <= '9'; });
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
      fail(*node, key,
           "expected a sequence of 3 numbers, got " +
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
    if (node->kind != Node::Kind::kScalar || !node->plain || !integer_syntax(node->scalar, true, digits))
      fail(*node, key, "expected an integer, got " + describe(*node));
    const auto parsed = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    // Digits beyond long long are out of any range; anything else from_chars refuses is not an integer.
    if (parsed.ec != std::errc() && parsed.ec != std::errc::result_out_of_range)
      fail(*node, key, "expected an integer, got " + describe(*node));
    if (parsed.ec == std::errc::result_out_of_range || value < range.lo || value > range.hi)
      fail(*node, key, "must be " + range.text() + " (got " + node->scalar + ")");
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
    if (node->kind != Node::Kind::kScalar || node->scalar.empty())
      fail(*node, key, "expected a non-empty string, got " + describe(*node));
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
    if (node != nullptr && node->kind != Node::Kind::kMap)
      fail(*node, key, "expected a map of keys, got " + describe(*node));
    read_map(reader_, node, child_path(path_, key), read);
  }

  /// The sequence at key (checked to be one), or null when absent.
  const Node* sequence(const char* key) {
    const Node* node = take(key);
    if (node != nullptr && node->kind != Node::Kind::kSequence)
      fail(*node, key, "expected a sequence, got " + describe(*node));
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
    if (node.kind != Node::Kind::kScalar || !node.plain)
      fail(node, key, entry + "expected a number, got " + describe(node));
    std::string text = node.scalar;
    if (!text.empty() && text[0] == '+') text.erase(0, 1);
    // YAML's .inf, -.inf, .nan (from_chars reads neither these nor a leading '+').
    if (text == ".inf" || text == ".Inf" || text == ".INF" || text == "-.inf" || text == "-.Inf" || text == "-.INF" ||
        text == ".nan" || text == ".NaN" || text == ".NAN")
      fail(node, key, entry + "expected a finite number, got " + node.scalar);
    double value = 0.0;
    const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
    if (result.ec == std::errc::result_out_of_range)
      fail(node, key, entry + "expected a finite number, got " + node.scalar);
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
//
// Every number has a range. Beyond what the mathematics needs (a mass > 0, psi < 1), the ranges keep every
// run finite and bounded in time (trial length, substeps, trials, horizon), every physical parameter within
// what a robot arm on a bench can be, and the arithmetic of the simulation far from overflow. They are
// generous on purpose, with room around every configuration shipped or studied (deploy/study): they refuse
// what cannot be meant (a 1e300 kg link, 2^31 trials), not what is merely unusual. What a range cannot see
// (a learning loop that diverges, a stiff contact) is for --check to report.

constexpr double kPi = 3.14159265358979323846;
/// A joint 1 (z1, prismatic) position: a vertical axis of metres [m].
const Range kPrismatic = closed(-10.0, 10.0);
/// A joint 2, 3 (revolute) position: at most a turn either way [rad].
const Range kRevolute = closed(-2.0 * kPi, 2.0 * kPi);
/// A difference of two positions of those ranges (a travel, a depth) [m, rad].
const Range kPrismaticTravel = closed(-20.0, 20.0);
const Range kRevoluteTravel = closed(-4.0 * kPi, 4.0 * kPi);
/// Servo and learning gains, command offsets [u per unit of the error; u]: the defaults are 1 to 400.
const Range kGain = closed(0.0, 1.0e6);
/// Forces of the sensor-noise models [N]: a force sensor's range is hundreds of N.
const Range kNoiseForce = closed(0.0, 1.0e4);
/// idl/mrlc.idl MAX_TRIAL_STEPS: a trial's feedforward and traces must fit the DDS types.
constexpr int kMaxTrialSteps = 8192;
/// Blend durations [samples of f_s]: up to 11 h at 244 Hz; a longer blend does not move within a trial.
constexpr int kMaxSegmentSamples = 10000000;
/// Force-noise stages: each acts on every sample; five models make a handful of stages meaningful.
constexpr std::size_t kMaxForceNoiseStages = 16;

void read_task(Section& s, TaskConfig& c) {
  s.number("sample_rate_Hz", c.sample_rate_Hz, closed(1.0, 1.0e5));  // encoders and force sensors: Hz to tens of kHz
  s.integer("control_period_samples", c.control_period_samples, {1, 1000});
  // N: also the lifted analysis of --check, whose matrices grow as N^2 (8192: ~10 GB).
  s.integer("steps", c.steps, {2, kMaxTrialSteps});
  s.number("z1_start_m", c.z1_start_m, kPrismatic);  // and within the joint limits, checked below
  s.number("z1_depth_m", c.z1_depth_m, kPrismaticTravel);
  s.integer("z1_segment_samples", c.z1_segment_samples, {1, kMaxSegmentSamples});
  s.vec3("theta_start", c.theta_start, {kPrismatic, kRevolute, kRevolute});  // entry 1 unused (z1_start_m)
  s.vec3("theta_travel", c.theta_travel, {kPrismaticTravel, kRevoluteTravel, kRevoluteTravel});  // entry 1 unused
  s.integer("theta_segment_samples", c.theta_segment_samples, {1, kMaxSegmentSamples});
}

void read_reference_model(Section& s, ReferenceModelConfig& c) {
  using D = ReferenceModelConfig::Discretisation;
  // A target impedance a robot can be asked for (defaults 40-50, 200, 800-1000); the loader refuses an
  // unstable discretisation below.
  s.vec3("mass_Mm", c.mass_Mm, closed(1.0e-3, 1.0e6));
  s.vec3("damping_Cm", c.damping_Cm, closed(0.0, 1.0e8));
  s.vec3("stiffness_Km", c.stiffness_Km, closed(0.0, 1.0e10));
  s.choice("discretisation", c.discretisation, {{"euler", D::kEuler}, {"zoh", D::kZeroOrderHold}});
}

void read_plant(Section& s, PlantConfig& c) {
  using E = PlantConfig::Engine;
  s.choice("engine", c.engine, {{"analytic", E::kAnalytic}, {"mujoco", E::kMujoco}});
  s.map("mujoco", [&](Section& t) {
    using C = MujocoConfig::Contact;
    t.choice("contact", c.mujoco.contact, {{"hertz", C::kHertz}, {"native", C::kNative}});
  });
  s.vec3("link_mass_kg", c.link_mass_kg, left_open(0.0, 1000.0));  // an arm's links: kilograms to hundreds
  s.number("link2_length_m", c.link2_length_m, left_open(0.0, 10.0));
  s.number("link3_length_m", c.link3_length_m, left_open(0.0, 10.0));
  s.vec3("rotor_inertia", c.rotor_inertia, left_open(0.0, 1.0e4));
  // Also bounded by the explicit integration (check_integration_step below).
  s.vec3("viscous_friction", c.viscous_friction, closed(0.0, 1.0e6));
  s.number("gravity_mps2", c.gravity_mps2, closed(0.0, 100.0));          // 0 (horizontal) to 10 g
  s.number("counterbalance_N", c.counterbalance_N, closed(0.0, 1.0e6));  // up to ~3 links x 1000 kg x 10 g
  s.vec3("drive_gain", c.drive_gain, closed(1.0e-6, 1.0e6));             // the inertia-scaled gain divides by it
  s.vec3("effort_limit", c.effort_limit, left_open(0.0, 1.0e7));
  const bool lower = s.vec3("joint_lower", c.joint_lower, {kPrismatic, kRevolute, kRevolute});
  const bool upper = s.vec3("joint_upper", c.joint_upper, {kPrismatic, kRevolute, kRevolute});
  if (lower && upper) {
    for (int i = 0; i < kJoints; ++i) {
      if (!(c.joint_lower[i] < c.joint_upper[i])) {
        s.refuse("joint_upper", "entry " + std::to_string(i + 1) + " must be > joint_lower (got " +
                                    format_number(c.joint_upper[i]) + " <= " + format_number(c.joint_lower[i]) + ")");
      }
    }
  }
  s.vec3("limit_stiffness", c.limit_stiffness, closed(0.0, 1.0e10));  // and the integration, below
  s.vec3("limit_damping", c.limit_damping, closed(0.0, 1.0e8));       // and the integration, below
  // RK4 steps per Delta: the cost of every trial (and of --check, ~20 trials) is linear in it; 1000 is
  // ~4 s of CPU for --check of the default task, and a step of 20 us, far finer than any stiffness here needs.
  s.integer("substeps", c.substeps, {1, 1000});
}

void read_surface(Section& s, SurfaceConfig& c) {
  s.boolean("enabled", c.enabled);
  s.number("height_m", c.height_m, kPrismatic);
  s.number("height_variation_m", c.height_variation_m, closed(0.0, 1.0));
  s.number("stiffness", c.stiffness, closed(0.0, 1.0e10));  // Hertz k of steel on steel is ~1e9-1e10
  s.number("exponent", c.exponent, closed(1.0, 3.0));
  s.number("damping", c.damping, closed(0.0, 1.0e10));
}

void read_servo(Section& s, ServoConfig& c) {
  s.vec3("kp", c.kp, kGain);
  s.vec3("kv", c.kv, kGain);
}

void read_model_based(Section& s, ModelBasedConfig& c) {
  using C = ModelBasedConfig::Contact;
  using U = ModelBasedConfig::Update;
  s.choice("update", c.update, {{"norm_optimal", U::kNormOptimal}, {"gradient", U::kGradient}});
  // 0 would be the exact inverse of the model (no step penalty): singular where a drive saturates.
  s.number("lambda", c.lambda, left_open(0.0, 1.0e6));
  s.number("step", c.step, open(0.0, 2.0));  // for (0, 2) the linear model's error cannot grow, under either law
  // Each iteration is one model trial with its Jacobians and a Riccati solve (~ms at N = 720).
  s.integer("model_iterations", c.model_iterations, {1, 50});
  s.integer("model_substeps", c.model_substeps, {1, 1000});
  s.choice("contact", c.contact, {{"measured", C::kMeasured}, {"configured", C::kConfigured}});
  // A deliberately wrong model: a tenth to ten times the plant's masses, a hundredth to a hundred times its surface.
  s.number("model_mass_scale", c.model_mass_scale, closed(0.1, 10.0));
  s.number("model_stiffness_scale", c.model_stiffness_scale, closed(0.01, 100.0));
}

void read_learning(Section& s, LearningConfig& c) {
  using G = LearningConfig::Gain;
  using L = LearningConfig::Law;
  s.choice("law", c.law,
           {{"model_reference", L::kModelReference},
            {"trajectory", L::kTrajectory},
            {"none", L::kNone},
            {"model_based", L::kModelBased}});
  s.choice("gain", c.gain, {{"constant", G::kConstant}, {"inertia_scaled", G::kInertiaScaled}});
  s.vec3("L1", c.L1, kGain);
  s.vec3("L2", c.L2, kGain);
  s.number("rho", c.rho, open(0.0, 10.0));  // (50) needs rho < 2; larger is a design --check flags
  s.number("forgetting_factor_psi", c.forgetting_factor_psi, closed_open(0.0, 1.0));
  s.vec3("bias_m0", c.bias_m0, closed(-1.0e6, 1.0e6));
  s.map("model_based", [&](Section& t) { read_model_based(t, c.model_based); });
}

void read_measurement(Section& s, MeasurementConfig& c) {
  using V = MeasurementConfig::Velocity;
  s.boolean("encoder_quantisation", c.encoder_quantisation);
  s.number("joint1_m_per_pulse", c.joint1_m_per_pulse, closed(1.0e-9, 1.0e-2));  // a nanometre to a centimetre
  // Encoder lines, counts per line, gear ratio: up to 1e7 x 1024 x 1e4 counts a turn, still coarser than
  // the rounding of an angle in a double. Entry 1 of pulses_per_rev and gear_ratio is unused.
  s.vec3("pulses_per_rev", c.pulses_per_rev, {closed(0.0, 1.0e7), closed(1.0, 1.0e7), closed(1.0, 1.0e7)});
  s.number("quadrature", c.quadrature, closed(1.0, 1024.0));
  s.vec3("gear_ratio", c.gear_ratio, closed(1.0e-3, 1.0e4));
  s.choice("velocity", c.velocity, {{"exact", V::kTrue}, {"backward_difference", V::kBackwardDifference}});
}

/// A stage has the key model and exactly the parameters of that model.
void read_force_noise_stage(Section& s, ForceNoiseStage& c) {
  using M = ForceNoiseStage::Model;
  if (!s.choice("model", c.model,
                {{"uniform", M::kUniform},
                 {"gaussian", M::kGaussian},
                 {"quantised", M::kQuantised},
                 {"bias_drift", M::kBiasDrift},
                 {"outlier", M::kOutlier}})) {
    return;
  }
  switch (c.model) {
    case M::kUniform:
      s.number("bound_N", c.bound_N, kNoiseForce);
      break;
    case M::kGaussian:
      s.number("sigma_N", c.sigma_N, kNoiseForce);
      break;
    case M::kQuantised:
      s.number("step_N", c.step_N, kNoiseForce);
      break;
    case M::kBiasDrift:
      s.number("bias_N", c.bias_N, closed(-1.0e4, 1.0e4));  // a bias may have either sign
      s.number("drift_N_per_sqrt_s", c.drift_N_per_sqrt_s, kNoiseForce);
      break;
    case M::kOutlier:
      s.number("probability", c.probability, closed(0.0, 1.0));
      s.number("magnitude_N", c.magnitude_N, closed(0.0, 1.0e5));
      break;
  }
}

void read_disturbance(Section& s, DisturbanceConfig& c) {
  s.vec3("fluctuation_bound", c.fluctuation_bound, kNoiseForce);  // [u]: the default effort limits are 40-400
  s.vec3("initial_position_error", c.initial_position_error, closed(0.0, 1.0));  // and within the limits, below
  s.vec3("initial_velocity_error", c.initial_velocity_error, closed(0.0, 10.0));
}

void read_analysis(Section& s, AnalysisConfig& c) {
  // Each trial of the horizon is one product with the lifted map, O((3N)^2): ~3 ms at N = 720, ~0.5 s at
  // N = 8192, so 1000 trials (20 times the default) is seconds on the default task, minutes at the largest N.
  s.integer("horizon_trials", c.horizon_trials, {1, 1000});
  s.number("growth_limit", c.growth_limit, left_open(1.0, 1.0e12));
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
  // 10000 trials of the default task: ~1 min in process and a steps.csv of ~3 GB.
  s.integer("trials", c.trials, {1, 10000});
  s.unsigned64("seed", c.seed);
}

void read_recording(Section& s, RecordingConfig& c) {
  using C = RecordingConfig::Compression;
  s.boolean("mcap", c.mcap);
  s.choice("mcap_compression", c.mcap_compression, {{"zstd", C::kZstd}, {"lz4", C::kLz4}, {"none", C::kNone}});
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
      if (stages->items.size() > kMaxForceNoiseStages)
        throw ConfigError(stages->source, "force_noise",
                          "at most " + std::to_string(kMaxForceNoiseStages) + " stages (got " +
                              std::to_string(stages->items.size()) + ")");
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
    s.map("recording", [&](Section& t) { read_recording(t, c.recording); });
  });
}

// ---------------------------------------------------------------------------------------------------------
// Checks across keys, once every key has passed its own.

/// The source that gave the value at key_path ("" when absent).
std::string source_at(const Node& tree, const std::string& key_path) {
  const Node* node = &tree;
  for (std::size_t begin = 0; node != nullptr;) {
    const auto dot = key_path.find('.', begin);
    node = node->kind == Node::Kind::kMap
               ? node->find(key_path.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin))
               : nullptr;
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  return node == nullptr ? "" : node->source;
}

[[noreturn]] void refuse_at(const Node& tree, const std::string& key_path, const std::string& reason) {
  throw ConfigError(source_at(tree, key_path), key_path, reason);
}

/// The start pose (z1_start_m, theta_start 2, 3), every start the re-initialisation error (A4) may draw
/// around it, and the far ends of the reference (53) must lie within the joint limits: beyond them the arm
/// starts in, or is asked into, an end stop.
void check_poses_within_limits(const Node& tree, const Config& c) {
  const PlantConfig& p = c.plant;
  const TaskConfig& t = c.task;
  const Vec3 start(t.z1_start_m, t.theta_start[1], t.theta_start[2]);
  const auto inside = [&](int i, double value) { return value >= p.joint_lower[i] && value <= p.joint_upper[i]; };
  const auto limits = [&](int i) {
    return "the joint limits [" + format_number(p.joint_lower[i]) + ", " + format_number(p.joint_upper[i]) +
           "] (plant.joint_lower, plant.joint_upper)";
  };
  const auto entry = [](int i) { return "entry " + std::to_string(i + 1) + ": "; };

  if (!inside(0, start[0]))
    refuse_at(tree, "task.z1_start_m",
              "the start pose must lie within the joint limits: z1 = " + format_number(start[0]) + " is outside " +
                  limits(0));
  for (int i = 1; i < kJoints; ++i) {
    if (!inside(i, start[i]))
      refuse_at(tree, "task.theta_start",
                entry(i) + "the start pose must lie within the joint limits: " + format_number(start[i]) +
                    " is outside " + limits(i));
  }
  const Vec3& error = c.disturbance.initial_position_error;
  for (int i = 0; i < kJoints; ++i) {
    if (!inside(i, start[i] - error[i]) || !inside(i, start[i] + error[i]))
      refuse_at(tree, "disturbance.initial_position_error",
                entry(i) + "the start pose +- this, [" + format_number(start[i] - error[i]) + ", " +
                    format_number(start[i] + error[i]) + "], must lie within " + limits(i));
  }
  if (!inside(0, start[0] - t.z1_depth_m))
    refuse_at(tree, "task.z1_depth_m",
              "the reference reaches z1_start_m - z1_depth_m = " + format_number(start[0] - t.z1_depth_m) +
                  ", outside " + limits(0));
  for (int i = 1; i < kJoints; ++i) {
    if (!inside(i, start[i] + t.theta_travel[i]))
      refuse_at(tree, "task.theta_travel",
                entry(i) + "the reference reaches theta_start + theta_travel = " +
                    format_number(start[i] + t.theta_travel[i]) + ", outside " + limits(i));
  }
}

/// A bound of the explicit integration of the plant that can be stated. RK4 with a step h is stable on a
/// linear mode x' = lambda x only for h |lambda| <= 2.785 on the negative real axis (a damper) and
/// <= 2.828 on the imaginary axis (a spring). A viscous mode of joint i is at least as fast as b_i / M_ii
/// (the Rayleigh quotient of M^-1 B at the unit vector of joint i), and an end stop's spring at least as
/// fast as sqrt(k_i / M_ii). With M_ii at its smallest within the joint limits, a product above those
/// limits means the integration diverges at a pose the arm can take. The condition is necessary, not
/// sufficient: a simulation that diverges all the same is reported by --check as numerically unstable.
void check_integration_step(const Node& tree, const Config& c) {
  const PlantConfig& p = c.plant;
  const double h = c.task.control_period_s() / p.substeps;
  // M depends on theta3 alone, and M22 through cos(theta3): its smallest is at an end of the range or at
  // an odd multiple of pi inside it.
  const ScaraModel model(p);
  std::vector<double> elbow = {p.joint_lower[2], p.joint_upper[2]};
  for (double k = std::ceil((p.joint_lower[2] - kPi) / (2.0 * kPi)); kPi + 2.0 * kPi * k <= p.joint_upper[2]; k += 1.0)
    elbow.push_back(kPi + 2.0 * kPi * k);
  Vec3 inertia = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (const double theta3 : elbow) inertia = inertia.cwiseMin(model.mass_matrix(Vec3(0.0, 0.0, theta3)).diagonal());

  constexpr double kRealAxis = 2.785, kImaginaryAxis = 2.828;
  const auto refuse = [&](const std::string& key, int i, const std::string& what, double rate, double limit,
                          const std::string& lower) {
    const double needed = std::ceil(c.task.control_period_s() * rate / limit);
    std::ostringstream reason;
    reason << "entry " << i + 1 << " is too large for the explicit integration of the plant: " << what << " = "
           << h * rate << " > " << limit << ", where RK4 diverges (h = Delta / plant.substeps = " << h << " s; M_"
           << i + 1 << i + 1 << " = " << inertia[i] << ", the smallest inertia of joint " << i + 1
           << " within the joint limits); lower " << lower
           << (needed <= 1000.0 ? " or raise plant.substeps to " + format_number(needed) : "");
    refuse_at(tree, key, reason.str());
  };
  for (int i = 0; i < kJoints; ++i) {
    const double viscous = p.viscous_friction[i] / inertia[i];
    if (h * viscous > kRealAxis) refuse("plant.viscous_friction", i, "h b / M", viscous, kRealAxis, "it");
    // Inside an end stop its damping adds to the friction.
    const double stop = (p.viscous_friction[i] + p.limit_damping[i]) / inertia[i];
    if (h * stop > kRealAxis)
      refuse("plant.limit_damping", i, "inside the end stop, h (viscous_friction + limit_damping) / M", stop, kRealAxis,
             "it or plant.viscous_friction");
    const double spring = std::sqrt(p.limit_stiffness[i] / inertia[i]);
    if (h * spring > kImaginaryAxis)
      refuse("plant.limit_stiffness", i, "h sqrt(limit_stiffness / M)", spring, kImaginaryAxis, "it");
  }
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
  for (const auto& given : files) {
    // Not in the working directory: the installed copy (mrlc/data_files.h), named by its full path.
    const std::string file = find_data_file(given);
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
      reason +=
          "; also missing: " +
          join(std::vector<std::string>(missing.begin() + 1, missing.begin() + 1 + static_cast<std::ptrdiff_t>(shown)),
               ", ");
      if (missing.size() - 1 > shown) reason += " and " + std::to_string(missing.size() - 1 - shown) + " more";
    }
    throw ConfigError(files.empty() ? std::string("no configuration file") : join(files, ", "), missing.front(),
                      reason);
  }

  check_poses_within_limits(tree, loaded.config);
  check_integration_step(tree, loaded.config);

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
  if (!out.good())
    throw ConfigError(join(loaded.sources, ", "), "", "cannot emit the effective configuration: " + out.GetLastError());
  loaded.effective_yaml = std::string(out.c_str()) + "\n";
  return loaded;
}

}  // namespace mrlc
