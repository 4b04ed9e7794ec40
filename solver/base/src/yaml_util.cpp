#include "vpsc/yaml_util.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/mark.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <vector>

#include "vpsc/errors.hpp"
#include "vpsc/geometry.hpp"

namespace vpsc {

namespace {

/// Reads a YAML file's events (yaml-cpp's parser, before any node is built) and throws ConfigError at the
/// first key that a mapping gives twice, at an alias used as a key, and at the start of a second document.
/// yaml-cpp's node tree keeps the first value of a repeated key and drops the second without a word (an
/// alias key resolves to the key it refers to: a repeat the names cannot show), and YAML::Load reads the
/// first document only, so the check has to see the keys and documents as they are parsed, with their lines.
/// Working on events also means an alias is one event, not a copy of what it refers to: a file of nested
/// aliases cannot make the check expand it.
class StrictYamlCheck : public YAML::EventHandler {
 public:
  explicit StrictYamlCheck(std::string file) : file_(std::move(file)) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    // The mark is the second document's `---`, or its first node after a `...`.
    if (documents_++ > 0) {
      throw ConfigError(file_ + ": line " + std::to_string(mark.line + 1) +
                        ": a second YAML document (after a `---` or `...`); a params file is one document, "
                        "and the loader would ignore everything from here on");
    }
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { leaf(mark, nullptr); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    if (atKey()) {
      const std::string where = path(levels_.size() - 1);
      throw ConfigError(file_ + ": " + (where.empty() ? "(top level)" : where) + ": line " +
                        std::to_string(mark.line + 1) + ": an alias used as a key (column " +
                        std::to_string(mark.column + 1) +
                        "); write the key out (an alias may only be a value)");
    }
    leaf(mark, nullptr);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    leaf(mark, &value);
  }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    open(false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(true);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Level {
    bool is_map = false;
    bool at_key = true;  // map: the next node is a key (else the value of `key`)
    std::string key;     // map: the key whose value is being read ("?" for a key that is not a plain name)
    size_t index = 0;    // sequence: the item being read
    std::map<std::string, YAML::Mark> seen;  // map: each plain key and where it was
  };

  /// The dotted path of the node being read at `depth` (as YamlMap::where writes it).
  std::string path(size_t depth) const {
    std::string p;
    for (size_t i = 0; i < depth; ++i) {
      const Level& l = levels_[i];
      if (l.is_map)
        p += (p.empty() ? "" : ".") + l.key;
      else
        p += "[" + std::to_string(l.index) + "]";
    }
    return p;
  }

  /// Whether the next node is a key of a map.
  bool atKey() const { return !levels_.empty() && levels_.back().is_map && levels_.back().at_key; }

  /// A scalar (`value`), a null or an alias value (nullptr): a key of a map, or a value.
  void leaf(const YAML::Mark& mark, const std::string* value) {
    if (atKey()) {
      Level& map = levels_.back();
      map.at_key = false;
      // A null key has no plain name; YamlMap::keys() reports it when the map is read.
      map.key = value ? *value : "?";
      if (!value) return;
      const auto [it, first] = map.seen.emplace(*value, mark);
      if (!first) throw ConfigError(duplicate(it->second, mark));
      return;
    }
    valueDone();
  }
  void open(bool is_map) {
    // A map or sequence used as a key: no plain name (YamlMap::keys() reports it); its value comes next.
    if (!levels_.empty() && levels_.back().is_map && levels_.back().at_key) levels_.back().key = "?";
    Level level;
    level.is_map = is_map;
    levels_.push_back(std::move(level));
  }
  void close() {
    levels_.pop_back();
    if (!levels_.empty() && levels_.back().is_map && levels_.back().at_key) {
      levels_.back().at_key = false;  // the container was a key
      return;
    }
    valueDone();
  }
  void valueDone() {
    if (levels_.empty()) return;
    Level& l = levels_.back();
    if (l.is_map)
      l.at_key = true;
    else
      ++l.index;
  }
  std::string duplicate(const YAML::Mark& first, const YAML::Mark& again) const {
    const std::string key = levels_.back().key;
    const std::string where = path(levels_.size());
    // yaml-cpp's marks count lines and columns from 0.
    const std::string lines = first.line == again.line
                                  ? "twice on line " + std::to_string(first.line + 1) + " (columns " +
                                        std::to_string(first.column + 1) + " and " +
                                        std::to_string(again.column + 1) + ")"
                                  : "at line " + std::to_string(first.line + 1) + " and again at line " +
                                        std::to_string(again.line + 1);
    return file_ + ": " + where + ": duplicate key '" + key + "', " + lines +
           "; a key may be given once per map (which value was meant?)";
  }

  std::string file_;
  std::vector<Level> levels_;
  int documents_ = 0;  // started so far
};

}  // namespace

YamlMap YamlMap::loadFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw ConfigError(path + ": file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open: " + std::strerror(errno));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  YAML::Node root;
  try {
    // The same (first) document that YAML::Load reads, checked first for keys given twice and alias keys;
    // then the start of a second document, which YAML::Load would ignore, is refused.
    std::istringstream events(text);
    YAML::Parser parser(events);
    StrictYamlCheck check(path);
    if (parser.HandleNextDocument(check)) parser.HandleNextDocument(check);
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": YAML syntax error: " + e.what());
  }
  if (!root.IsMap()) throw ConfigError(path + ": the top level must be a map of keys");
  return YamlMap(root, path, "");
}

YamlMap YamlMap::loadFileWithExtends(const std::string& path) {
  // The chain from the file named here to its last base, each with its canonical path for the cycle check.
  std::vector<YamlMap> chain;
  std::vector<std::filesystem::path> canonical;
  std::string next = path;
  while (true) {
    chain.push_back(loadFile(next));
    canonical.push_back(std::filesystem::weakly_canonical(next));
    const YamlMap& current = chain.back();
    if (!current.node_["extends"].IsDefined()) break;
    const YAML::Node extends = current.node_["extends"];
    if (!extends.IsScalar() || extends.Scalar().empty()) {
      throw ConfigError(current.where("extends") +
                        ": expected the path of a base params file (relative to this file's folder)");
    }
    const std::string named = extends.Scalar();
    next = resolveRelativeTo(current.file(), named);
    const std::string where = current.where("extends") + ": '" + named + "'";
    if (!std::filesystem::is_regular_file(next)) throw ConfigError(where + ": file not found (" + next + ")");
    const std::filesystem::path next_canonical = std::filesystem::weakly_canonical(next);
    if (std::find(canonical.begin(), canonical.end(), next_canonical) != canonical.end()) {
      std::string cycle;
      for (const YamlMap& m : chain) cycle += m.file() + " -> ";
      throw ConfigError(where + ": the extends chain comes back to a file already in it (" + cycle + next +
                        "); a file may not extend itself, directly or through others");
    }
  }
  auto origins = std::make_shared<Origins>();
  // Keys in the order the base files give them, then each extending file's new keys; a key given again
  // replaces the value in place.
  std::vector<std::pair<std::string, YAML::Node>> keys;
  for (auto m = chain.rbegin(); m != chain.rend(); ++m) {
    for (const std::string& key : m->keys()) {
      if (key == "extends") continue;
      auto given = std::find_if(keys.begin(), keys.end(), [&](const auto& kv) { return kv.first == key; });
      if (given == keys.end())
        keys.emplace_back(key, m->node_[key]);
      else
        given->second = m->node_[key];
      origins->file_of_key[key] = m->file();
    }
  }
  for (size_t i = 0; i < chain.size(); ++i)
    origins->chain += (i == 0 ? "" : ", which extends ") + chain[i].file();
  YAML::Node merged(YAML::NodeType::Map);
  for (const auto& [key, value] : keys) merged[key] = value;
  YamlMap result(merged, path, "");
  if (chain.size() > 1) result.origins_ = std::move(origins);
  return result;
}

YamlMap::YamlMap(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

const std::string& YamlMap::fileOf(const std::string& key) const {
  if (origins_) {
    const auto it = origins_->file_of_key.find(key);
    if (it != origins_->file_of_key.end()) return it->second;
  }
  return file_;
}

std::string YamlMap::where(const std::string& key) const {
  std::string full = path_;
  if (!key.empty()) full += (full.empty() ? "" : ".") + key;
  // A key no file of an extends chain gives: name the whole chain, any of which could give it.
  const bool given = !origins_ || origins_->file_of_key.count(key) > 0;
  const std::string file = key.empty() || given ? fileOf(key) : origins_->chain;
  return file + ": " + (full.empty() ? "(top level)" : full);
}

bool YamlMap::has(const std::string& key) const {
  return node_[key].IsDefined() && !node_[key].IsNull();
}

std::vector<std::string> YamlMap::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_) {
    // A key that is not a scalar (a null, a sequence, a map) has no name to check or to report. (Found by
    // tests/fuzz: fuzz_params; yaml-cpp's conversion exception escaped the loaders.)
    if (!kv.first.IsScalar()) {
      throw ConfigError(where() + ": a key that is not a plain name (" +
                        (kv.first.IsNull()       ? "empty"
                         : kv.first.IsSequence() ? "a list"
                                                 : "a map") +
                        ")");
    }
    out.push_back(kv.first.Scalar());
  }
  return out;
}

void YamlMap::allowOnly(std::initializer_list<const char*> allowed) const {
  allowOnly(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void YamlMap::allowOnly(const std::vector<std::string>& allowed) const {
  for (const auto& key : keys()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string valid;
      for (const auto& a : allowed) valid += (valid.empty() ? "" : ", ") + a;
      throw ConfigError(where(key) + ": unknown key; valid keys here: " + valid);
    }
  }
}

YAML::Node YamlMap::child(const std::string& key) const {
  if (!has(key)) throw ConfigError(where(key) + ": required key is missing");
  return node_[key];
}

YamlMap YamlMap::map(const std::string& key) const {
  const YAML::Node n = child(key);
  if (!n.IsMap()) throw ConfigError(where(key) + ": expected a map");
  return YamlMap(n, fileOf(key), path_.empty() ? key : path_ + "." + key);
}

std::string YamlMap::string(const std::string& key) const {
  const YAML::Node n = child(key);
  if (!n.IsScalar()) throw ConfigError(where(key) + ": expected a string");
  return n.as<std::string>();
}

double YamlMap::number(const std::string& key, double lo, double hi, const char* unit) const {
  const YAML::Node n = child(key);
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    throw ConfigError(where(key) + ": expected a finite number, got '" +
                      (n.IsScalar() ? n.Scalar() : "(not a scalar)") + "'");
  }
  if (v < lo || v > hi) {
    std::ostringstream msg;
    msg << where(key) << ": value " << v << unit << " is out of range; valid: [" << lo << ", " << hi << "]"
        << unit;
    throw ConfigError(msg.str());
  }
  return v;
}

int YamlMap::integer(const std::string& key, int lo, int hi) const {
  const YAML::Node n = child(key);
  int v = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) {
    throw ConfigError(where(key) + ": expected an integer, got '" +
                      (n.IsScalar() ? n.Scalar() : "(not a scalar)") + "'");
  }
  if (v < lo || v > hi) {
    throw ConfigError(where(key) + ": value " + std::to_string(v) + " is out of range; valid: [" +
                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}

bool YamlMap::boolean(const std::string& key) const {
  const YAML::Node n = child(key);
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    throw ConfigError(where(key) + ": expected true or false, got '" +
                      (n.IsScalar() ? n.Scalar() : "(not a scalar)") + "'");
  }
  return v;
}

Eigen::VectorXd YamlMap::vector(const std::string& key, int expected_size) const {
  const YAML::Node n = child(key);
  if (!n.IsSequence()) throw ConfigError(where(key) + ": expected a list of numbers");
  if (expected_size >= 0 && static_cast<int>(n.size()) != expected_size) {
    throw ConfigError(where(key) + ": expected " + std::to_string(expected_size) + " numbers, got " +
                      std::to_string(n.size()));
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(n.size()));
  for (size_t i = 0; i < n.size(); ++i) {
    double x = 0.0;
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], x) || !std::isfinite(x)) {
      throw ConfigError(where(key) + ": element " + std::to_string(i) + " is not a finite number");
    }
    v[static_cast<Eigen::Index>(i)] = x;
  }
  return v;
}

Eigen::Isometry3d YamlMap::pose(const std::string& key) const {
  const YamlMap m = map(key);
  m.allowOnly({"xyz", "rpy"});
  const Eigen::Vector3d xyz = m.vector3("xyz");
  const Eigen::Vector3d rpy = m.vector3("rpy");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = xyz;
  X.linear() = rotationFromRpy(rpy[0], rpy[1], rpy[2]);
  return X;
}

std::vector<YamlMap> YamlMap::mapList(const std::string& key) const {
  const YAML::Node n = child(key);
  if (!n.IsSequence()) throw ConfigError(where(key) + ": expected a list of maps");
  std::vector<YamlMap> out;
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string p = (path_.empty() ? key : path_ + "." + key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) throw ConfigError(fileOf(key) + ": " + p + ": expected a map");
    out.emplace_back(n[i], fileOf(key), p);
  }
  return out;
}

std::vector<std::string> YamlMap::stringList(const std::string& key) const {
  const YAML::Node n = child(key);
  if (!n.IsSequence()) throw ConfigError(where(key) + ": expected a list of strings");
  std::vector<std::string> out;
  for (const auto& e : n) {
    if (!e.IsScalar()) throw ConfigError(where(key) + ": expected a list of strings");
    out.push_back(e.as<std::string>());
  }
  return out;
}

std::string resolveRelativeTo(const std::string& file, const std::string& relative) {
  const std::filesystem::path p(relative);
  if (p.is_absolute()) return relative;
  return (std::filesystem::path(file).parent_path() / p).lexically_normal().string();
}

}  // namespace vpsc
