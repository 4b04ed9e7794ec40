// Strict YAML reading: every key is expected, typed and range-checked; unknown keys and keys given twice are
// errors. Messages name the file and the dotted key path, the value found and what would be valid.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace vpsc {

/// A YAML map node with its file and key path, for error messages.
class YamlMap {
 public:
  /// Loads a file whose top level must be a map. Throws ConfigError for a missing file, a syntax error, or a
  /// key given twice in any map of the file (at any depth; both lines named: yaml-cpp keeps the first value).
  static YamlMap loadFile(const std::string& path);
  /// loadFile, and a top-level `extends: FILE` (relative to the file that says it) names a base file: the
  /// result has the base's top-level keys with this file's top-level keys replacing them whole (a map given
  /// here replaces the base's map of that name; nothing is merged inside it). A base may extend another; a
  /// chain that comes back to a file already in it is refused. `extends` itself is not a key of the result.
  /// Messages about a top-level key and everything in it name the file that gave it (fileOf).
  static YamlMap loadFileWithExtends(const std::string& path);
  YamlMap(YAML::Node node, std::string file, std::string path);

  /// The file this map was loaded from (for a loadFileWithExtends result: the file named to it).
  const std::string& file() const { return file_; }
  /// The file that gave top-level `key` (differs from file() only for a key a loadFileWithExtends result took
  /// from a base file); relative paths in that key's value are relative to it.
  const std::string& fileOf(const std::string& key) const;
  /// "file: key.path" prefix for messages about this map or a key in it.
  std::string where(const std::string& key = "") const;

  bool has(const std::string& key) const;
  /// Throws if the map has keys outside `allowed`, naming the unknown key and listing the valid ones.
  void allowOnly(std::initializer_list<const char*> allowed) const;
  void allowOnly(const std::vector<std::string>& allowed) const;
  std::vector<std::string> keys() const;

  YamlMap map(const std::string& key) const;
  std::string string(const std::string& key) const;
  /// A real number in [lo, hi]; `unit` is printed in messages.
  double number(const std::string& key, double lo, double hi, const char* unit = "") const;
  int integer(const std::string& key, int lo, int hi) const;
  bool boolean(const std::string& key) const;
  Eigen::VectorXd vector(const std::string& key, int expected_size = -1) const;  ///< -1: any size
  Eigen::Vector3d vector3(const std::string& key) const { return vector(key, 3); }
  /// A pose map {xyz: [x, y, z] (m), rpy: [roll, pitch, yaw] (rad, URDF convention)}.
  Eigen::Isometry3d pose(const std::string& key) const;
  /// A sequence of maps.
  std::vector<YamlMap> mapList(const std::string& key) const;
  std::vector<std::string> stringList(const std::string& key) const;

 private:
  YAML::Node child(const std::string& key) const;
  /// For the top level of a loadFileWithExtends result: which file gave each key, and the chain of files
  /// ("a.yaml, which extends b.yaml") for messages about a key that none of them gives.
  struct Origins {
    std::map<std::string, std::string> file_of_key;
    std::string chain;
  };
  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::shared_ptr<const Origins> origins_;  ///< null unless this is the top level of a file with `extends`
};

/// Resolves `relative` against the directory of `file` (absolute paths pass through).
std::string resolveRelativeTo(const std::string& file, const std::string& relative);

}  // namespace vpsc
