#pragma once
// Strict YAML reading for parameter structs. Every value read names its file, line and key path in
// errors; every map must be read through a YamlMap, whose Finish() refuses keys nobody asked for.
// A key given twice in one map is refused on loading (and again by YamlMap), never read as the
// first.
//
//   YamlMap m(node);
//   m.Get("speed", &params.speed, Positive());
//   m.Require("standoff", &params.standoff_mm, Positive());
//   m.Finish();  // throws on unknown keys

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace povscan {

/// The names of an enum's values in scene files and on the command line, in documentation order:
/// `const EnumNames<Axis> kAxisNames = {{"x", Axis::kX}, {"y", Axis::kY}};`.
template <typename E>
using EnumNames = std::vector<std::pair<const char*, E>>;

/// "a | b | c": the names of `names`, for messages and --help texts.
template <typename E>
std::string ListNames(const EnumNames<E>& names) {
  std::string list;
  for (const auto& [name, value] : names) list += (list.empty() ? "" : " | ") + std::string(name);
  return list;
}

/// The name of `value` in `names` ("?" if it has none).
template <typename E>
const char* NameOf(const EnumNames<E>& names, E value) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  return "?";
}

/// Parses `text` as one of `names`; false (and *out untouched) if it is none of them.
template <typename E>
bool ParseName(const EnumNames<E>& names, const std::string& text, E* out) {
  for (const auto& [name, v] : names)
    if (text == name) {
      *out = v;
      return true;
    }
  return false;
}

/// A YAML node together with the file it came from and its key path from the root.
class YamlNode {
 public:
  /// Wraps `node`, read from `file`, found at `key_path` ("" for the root).
  YamlNode(YAML::Node node, std::filesystem::path file, std::string key_path);

  /// "file:line" of this node, or just "file" if the node has no mark.
  std::string Where() const;
  /// "file:line key 'a.b.c'": the full error source for this node.
  std::string Source() const;
  /// The key path from the root, e.g. "scan.region.min".
  const std::string& key_path() const { return key_path_; }
  /// The file this node was read from.
  const std::filesystem::path& file() const { return file_; }
  /// The raw yaml-cpp node.
  const YAML::Node& raw() const { return node_; }
  /// True if the node is a map / sequence / scalar.
  bool IsMap() const { return node_.IsMap(); }
  bool IsSequence() const { return node_.IsSequence(); }
  bool IsScalar() const { return node_.IsScalar(); }

  /// The elements of a sequence (throws if this node is not one).
  std::vector<YamlNode> Elements() const;
  /// The child at `key` of a map node; the result may be undefined (see Defined()).
  YamlNode Child(const std::string& key) const;
  /// True if the node exists and is not null.
  bool Defined() const { return node_.IsDefined() && !node_.IsNull(); }

  /// Reads the scalar as a double / integer / bool / string, with a clear error on a wrong type.
  /// AsInt refuses a whole number a double cannot hold exactly (|v| > 2^53 - 1) as "out of the
  /// representable range", and a fraction as "not a whole number".
  double AsDouble() const;
  long long AsInt() const;
  /// Like AsInt, but the number must also fit an int ("out of the representable range" if not).
  int AsInt32() const;
  bool AsBool() const;
  std::string AsString() const;
  /// Reads a sequence of exactly N numbers.
  Eigen::Vector2d AsVector2() const;
  Eigen::Vector3d AsVector3() const;
  /// Resolves a path string against the folder of the file this node came from.
  std::filesystem::path AsPath() const;

 private:
  std::vector<double> AsNumbers(size_t n) const;
  long long AsIntIn(long long lo, long long hi) const;
  YAML::Node node_;
  std::filesystem::path file_;
  std::string key_path_;
};

/// A closed or open interval that a number must fall in; used by YamlMap::Get.
struct NumberRange {
  double min{-std::numeric_limits<double>::infinity()};
  double max{std::numeric_limits<double>::infinity()};
  bool min_inclusive{true};
  bool max_inclusive{true};
  /// True if v lies in the range.
  bool Contains(double v) const;
  /// E.g. "a number in (0, 1]".
  std::string Describe() const;
};
/// Numbers > 0.
inline NumberRange Positive() { return {0, std::numeric_limits<double>::infinity(), false, true}; }
/// Numbers >= 0.
inline NumberRange NonNegative() { return {0, std::numeric_limits<double>::infinity()}; }
/// Numbers in [lo, hi].
inline NumberRange Between(double lo, double hi) { return {lo, hi}; }

/// Reads the keys of one YAML map into a struct and refuses unknown keys at Finish().
class YamlMap {
 public:
  /// Starts reading `node`, which must be a map.
  explicit YamlMap(const YamlNode& node);

  /// True if `key` is present (and marks it as known).
  bool Has(const std::string& key);
  /// The child at `key`, marked as known; throws if it is missing.
  YamlNode Need(const std::string& key);
  /// The child at `key` if present, marked as known.
  std::optional<YamlNode> Maybe(const std::string& key);

  /// Reads an optional number into *out (kept as default when absent), checked against range.
  void Get(const std::string& key, double* out, NumberRange range = {});
  void Get(const std::string& key, int* out, NumberRange range = {});
  void Get(const std::string& key, bool* out);
  void Get(const std::string& key, std::string* out);
  /// Reads an optional string that must be one of `choices`.
  void GetChoice(const std::string& key, std::string* out, const std::vector<std::string>& choices);
  /// Reads an optional enum by its name in `names`; other text is an error listing the names.
  template <typename E>
  void GetEnum(const std::string& key, E* out, const EnumNames<E>& names) {
    if (auto c = Maybe(key)) {
      const std::string v = c->AsString();
      if (!ParseName(names, v, out)) ThrowNotOneOf(*c, v, ListNames(names));
    }
  }
  void Get(const std::string& key, Eigen::Vector2d* out);
  void Get(const std::string& key, Eigen::Vector3d* out);
  /// Like Get, but the key must be present.
  void Require(const std::string& key, double* out, NumberRange range = {});
  void Require(const std::string& key, Eigen::Vector2d* out);
  void Require(const std::string& key, Eigen::Vector3d* out);

  /// Throws on the first key that was never asked for, listing the known ones.
  void Finish() const;
  /// The map node itself.
  const YamlNode& node() const { return node_; }

 private:
  [[noreturn]] static void ThrowNotOneOf(const YamlNode& node,
                                         const std::string& value,
                                         const std::string& list);
  YamlNode node_;
  std::set<std::string> known_;
};

/// Loads a YAML file; a parse error names the file and line.
YamlNode LoadYamlFile(const std::filesystem::path& file);
/// Parses YAML text; `name` stands in for the file in messages, relative paths resolve against cwd.
YamlNode LoadYamlString(const std::string& text, const std::string& name = "<string>");

/// Throws Error at the second occurrence ("file:line key 'a.b'") of a key given twice in any map
/// under `root`, lists and aliases included. LoadYamlFile and LoadYamlString call it; a loader
/// that parses YAML by other means must call it too.
void RefuseDuplicateKeys(const YamlNode& root);

/// Throws Error at node's source unless value lies in range.
void CheckRange(const YamlNode& node, double value, const NumberRange& range);

}  // namespace povscan
