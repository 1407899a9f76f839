#include "core/yaml_reader.h"

#include <yaml-cpp/depthguard.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/system_reason.h"

namespace povscan {

YamlNode::YamlNode(YAML::Node node, std::filesystem::path file, std::string key_path)
    : node_(std::move(node)), file_(std::move(file)), key_path_(std::move(key_path)) {}

std::string YamlNode::Where() const {
  const YAML::Mark mark = node_.IsDefined() ? node_.Mark() : YAML::Mark::null_mark();
  if (mark.line < 0) return file_.string();
  return Str(file_.string(), ":", mark.line + 1);
}

std::string YamlNode::Source() const {
  if (key_path_.empty()) return Where();
  return Str(Where(), " key '", key_path_, "'");
}

std::vector<YamlNode> YamlNode::Elements() const {
  POVSCAN_THROW_UNLESS(node_.IsSequence(), Source(), "expected a list");
  std::vector<YamlNode> out;
  for (size_t i = 0; i < node_.size(); ++i) {
    out.emplace_back(node_[i], file_, Str(key_path_, "[", i, "]"));
  }
  return out;
}

YamlNode YamlNode::Child(const std::string& key) const {
  POVSCAN_THROW_UNLESS(node_.IsMap(), Source(), "expected a map with key '", key, "'");
  return YamlNode(node_[key], file_, key_path_.empty() ? key : key_path_ + "." + key);
}

namespace {
std::string ScalarText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}
}  // namespace

double YamlNode::AsDouble() const {
  POVSCAN_THROW_UNLESS(Defined(), Source(), "missing value; expected a number");
  POVSCAN_THROW_UNLESS(
      node_.IsScalar(), Source(), "got ", ScalarText(node_), "; expected a number");
  const std::string& s = node_.Scalar();
  for (const char* special : {".nan",
                              ".NaN",
                              ".NAN",
                              ".inf",
                              ".Inf",
                              ".INF",
                              "-.inf",
                              "-.Inf",
                              "-.INF",
                              "+.inf",
                              "+.Inf",
                              "+.INF"})
    POVSCAN_THROW_UNLESS(s != special, Source(), "value '", s, "' is not finite");
  double v = 0;
  POVSCAN_THROW_UNLESS(ParseNumber(s, &v), Source(), "value '", s, "' is not a number");
  POVSCAN_THROW_UNLESS(std::isfinite(v), Source(), "value '", s, "' is not finite");
  return v;
}

long long YamlNode::AsIntIn(long long lo, long long hi) const {
  const double v = AsDouble();
  POVSCAN_THROW_UNLESS(
      v == std::floor(v), Source(), "value '", node_.Scalar(), "' is not a whole number");
  POVSCAN_THROW_UNLESS(v >= static_cast<double>(lo) && v <= static_cast<double>(hi),
                       Source(),
                       "value '",
                       node_.Scalar(),
                       "' is out of the representable range; expected a whole number in [",
                       lo,
                       ", ",
                       hi,
                       "]");
  return static_cast<long long>(v);
}

long long YamlNode::AsInt() const {
  // Past 2^53 - 1 a double no longer holds every whole number: 2^53 + 1 would read as 2^53.
  constexpr long long kMaxExact = (1LL << 53) - 1;
  return AsIntIn(-kMaxExact, kMaxExact);
}

int YamlNode::AsInt32() const {
  return static_cast<int>(
      AsIntIn(std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}

bool YamlNode::AsBool() const {
  POVSCAN_THROW_UNLESS(Defined() && node_.IsScalar(),
                       Source(),
                       "got ",
                       ScalarText(node_),
                       "; expected true or false");
  const std::string& s = node_.Scalar();
  if (s == "true" || s == "True" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "False" || s == "no" || s == "off") return false;
  throw Error(Source(), Str("value '", s, "' is not a boolean; expected true or false"));
}

std::string YamlNode::AsString() const {
  POVSCAN_THROW_UNLESS(
      Defined() && node_.IsScalar(), Source(), "got ", ScalarText(node_), "; expected a string");
  return node_.Scalar();
}

std::vector<double> YamlNode::AsNumbers(size_t n) const {
  POVSCAN_THROW_UNLESS(node_.IsSequence() && node_.size() == n,
                       Source(),
                       "got ",
                       node_.IsSequence() ? Str("a list of ", node_.size()) : ScalarText(node_),
                       "; expected a list of ",
                       n,
                       " numbers");
  std::vector<double> v;
  for (const YamlNode& e : Elements()) v.push_back(e.AsDouble());
  return v;
}

Eigen::Vector2d YamlNode::AsVector2() const {
  const auto v = AsNumbers(2);
  return {v[0], v[1]};
}

Eigen::Vector3d YamlNode::AsVector3() const {
  const auto v = AsNumbers(3);
  return {v[0], v[1], v[2]};
}

std::filesystem::path YamlNode::AsPath() const {
  std::filesystem::path p = AsString();
  if (p.is_relative()) p = file_.parent_path() / p;
  return p.lexically_normal();
}

bool NumberRange::Contains(double v) const {
  const bool lo = min_inclusive ? v >= min : v > min;
  const bool hi = max_inclusive ? v <= max : v < max;
  return lo && hi;
}

std::string NumberRange::Describe() const {
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  if (has_min && has_max)
    return Str(
        "a number in ", min_inclusive ? "[" : "(", min, ", ", max, max_inclusive ? "]" : ")");
  if (has_min) return Str("a number ", min_inclusive ? ">= " : "> ", min);
  if (has_max) return Str("a number ", max_inclusive ? "<= " : "< ", max);
  return "a number";
}

void CheckRange(const YamlNode& node, double value, const NumberRange& range) {
  POVSCAN_THROW_UNLESS(range.Contains(value),
                       node.Source(),
                       "value ",
                       value,
                       " is out of range; expected ",
                       range.Describe());
}

namespace {

// "a.b" + "c" -> "a.b.c"; "" + "c" -> "c".
std::string JoinKey(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// Throws Error at the second of two equal keys of the map `map`. yaml-cpp keeps both pairs and a
// lookup finds the first, so `speed: 10` then `speed: 20` would silently read 10.
void RefuseDuplicatesIn(const YamlNode& map) {
  std::map<std::string, int> first_line;  // 0 for a node built in code, with no mark
  for (const auto& kv : map.raw()) {
    if (!kv.first.IsScalar()) continue;  // YamlMap::Finish refuses a key that is no plain name
    const std::string& key = kv.first.Scalar();
    const auto [it, first] = first_line.emplace(key, kv.first.Mark().line + 1);
    if (first) continue;
    throw Error(YamlNode(kv.first, map.file(), JoinKey(map.key_path(), key)).Source(),
                Str("duplicate key '",
                    key,
                    "'",
                    it->second > 0 ? Str(" (first at line ", it->second, ")") : "",
                    "; give each key once"));
  }
}

}  // namespace

YamlMap::YamlMap(const YamlNode& node) : node_(node) {
  POVSCAN_THROW_UNLESS(
      node.raw().IsMap(), node.Source(), "expected a map of keys, got ", ScalarText(node.raw()));
  RefuseDuplicatesIn(node);
}

namespace {

// A key written with nothing after it (`count:`) is YAML's null: refused, not read as absent,
// so that a value left out by mistake does not silently become the default.
void RefuseEmpty(const YamlNode& c) {
  POVSCAN_THROW_UNLESS(!(c.raw().IsDefined() && c.raw().IsNull()),
                       c.Source(),
                       "has no value; give one, or remove the key for its default");
}

}  // namespace

bool YamlMap::Has(const std::string& key) {
  known_.insert(key);
  const YamlNode c = node_.Child(key);
  RefuseEmpty(c);
  return c.Defined();
}

YamlNode YamlMap::Need(const std::string& key) {
  known_.insert(key);
  YamlNode c = node_.Child(key);
  RefuseEmpty(c);
  POVSCAN_THROW_UNLESS(c.Defined(), node_.Source(), "missing required key '", c.key_path(), "'");
  return c;
}

std::optional<YamlNode> YamlMap::Maybe(const std::string& key) {
  if (!Has(key)) return std::nullopt;
  return node_.Child(key);
}

void YamlMap::Get(const std::string& key, double* out, NumberRange range) {
  if (auto c = Maybe(key)) {
    *out = c->AsDouble();
    CheckRange(*c, *out, range);
  }
}

void YamlMap::Get(const std::string& key, int* out, NumberRange range) {
  if (auto c = Maybe(key)) {
    // The range first: it names the values that make sense, the int's bounds only what fits.
    CheckRange(*c, c->AsDouble(), range);
    *out = c->AsInt32();
  }
}

void YamlMap::Get(const std::string& key, bool* out) {
  if (auto c = Maybe(key)) *out = c->AsBool();
}

void YamlMap::Get(const std::string& key, std::string* out) {
  if (auto c = Maybe(key)) *out = c->AsString();
}

void YamlMap::GetChoice(const std::string& key,
                        std::string* out,
                        const std::vector<std::string>& choices) {
  if (auto c = Maybe(key)) {
    const std::string v = c->AsString();
    std::string list;
    for (const auto& ch : choices) list += (list.empty() ? "" : " | ") + ch;
    if (std::find(choices.begin(), choices.end(), v) == choices.end()) ThrowNotOneOf(*c, v, list);
    *out = v;
  }
}

void YamlMap::ThrowNotOneOf(const YamlNode& node,
                            const std::string& value,
                            const std::string& list) {
  throw Error(node.Source(), Str("value '", value, "' is not one of: ", list));
}

void YamlMap::Get(const std::string& key, Eigen::Vector2d* out) {
  if (auto c = Maybe(key)) *out = c->AsVector2();
}

void YamlMap::Get(const std::string& key, Eigen::Vector3d* out) {
  if (auto c = Maybe(key)) *out = c->AsVector3();
}

void YamlMap::Require(const std::string& key, double* out, NumberRange range) {
  const YamlNode c = Need(key);
  *out = c.AsDouble();
  CheckRange(c, *out, range);
}

void YamlMap::Require(const std::string& key, Eigen::Vector2d* out) {
  *out = Need(key).AsVector2();
}

void YamlMap::Require(const std::string& key, Eigen::Vector3d* out) {
  *out = Need(key).AsVector3();
}

void YamlMap::Finish() const {
  for (const auto& kv : node_.raw()) {
    // A key that is no plain name (empty, a list, a map: `{ !tag : ...}`, `{[a]: 1}`) cannot be
    // one of ours.
    POVSCAN_THROW_UNLESS(kv.first.IsScalar(),
                         YamlNode(kv.first, node_.file(), node_.key_path()).Source(),
                         "a key must be a plain name, not empty, a list or a map");
    const std::string key = kv.first.as<std::string>();
    if (known_.count(key)) continue;
    std::string list;
    for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
    const YamlNode bad(kv.first, node_.file(), JoinKey(node_.key_path(), key));
    throw Error(bad.Source(), Str("unknown key '", key, "'; expected one of: ", list));
  }
}

namespace {

// The maps and lists already walked: an alias is the very node of its anchor, so without this a
// few lines of nested aliases would make a walk of billions of nodes.
class SeenNodes {
 public:
  // True the first time `node` is offered.
  bool Insert(const YAML::Node& node) {
    std::vector<YAML::Node>& same_place = by_position_[node.Mark().pos];
    for (const YAML::Node& n : same_place)
      if (n.is(node)) return false;
    same_place.push_back(node);
    return true;
  }

 private:
  std::map<int, std::vector<YAML::Node>> by_position_;
};

// The maps and lists directly under `node`, in document order.
std::vector<YamlNode> Containers(const YamlNode& node) {
  std::vector<YamlNode> out;
  const YAML::Node& raw = node.raw();
  auto add = [&](const YAML::Node& child, const std::string& path) {
    if (child.IsMap() || child.IsSequence()) out.emplace_back(child, node.file(), path);
  };
  if (raw.IsMap()) {
    for (const auto& kv : raw)
      if (kv.first.IsScalar()) add(kv.second, JoinKey(node.key_path(), kv.first.Scalar()));
  } else if (raw.IsSequence()) {
    for (size_t i = 0; i < raw.size(); ++i) add(raw[i], Str(node.key_path(), "[", i, "]"));
  }
  return out;
}

}  // namespace

void RefuseDuplicateKeys(const YamlNode& root) {
  // Depth first without recursion (yaml-cpp allows 2000 levels), the first duplicate in the text
  // first.
  std::vector<YamlNode> todo = {root};
  SeenNodes seen;
  while (!todo.empty()) {
    const YamlNode node = todo.back();
    todo.pop_back();
    if (!(node.IsMap() || node.IsSequence()) || !seen.Insert(node.raw())) continue;
    if (node.IsMap()) RefuseDuplicatesIn(node);
    const std::vector<YamlNode> children = Containers(node);
    todo.insert(todo.end(), children.rbegin(), children.rend());
  }
}

namespace {
// yaml-cpp refuses nesting past its depth guard with the message "bad file"; say what it is.
std::string DeepMessage(const YAML::DeepRecursion& e) {
  return Str("YAML syntax error: nested more than ", e.depth(), " levels deep");
}
}  // namespace

YamlNode LoadYamlFile(const std::filesystem::path& file) {
  std::error_code ec;  // the throwing form throws for a name too long, say, past every catch
  POVSCAN_THROW_UNLESS(std::filesystem::is_regular_file(file, ec),
                       file.string(),
                       "no such file (or not a regular file)",
                       SystemReason(ec));
  try {
    YamlNode root(YAML::LoadFile(file.string()), file, "");
    RefuseDuplicateKeys(root);
    return root;
  } catch (const YAML::DeepRecursion& e) {
    throw Error(Str(file.string(), ":", e.mark.line + 1), DeepMessage(e));
  } catch (const YAML::Exception& e) {
    throw Error(Str(file.string(), ":", e.mark.line + 1), Str("YAML syntax error: ", e.msg));
  }
}

YamlNode LoadYamlString(const std::string& text, const std::string& name) {
  try {
    YamlNode root(YAML::Load(text), name, "");
    RefuseDuplicateKeys(root);
    return root;
  } catch (const YAML::DeepRecursion& e) {
    throw Error(Str(name, ":", e.mark.line + 1), DeepMessage(e));
  } catch (const YAML::Exception& e) {
    throw Error(Str(name, ":", e.mark.line + 1), Str("YAML syntax error: ", e.msg));
  }
}

}  // namespace povscan
