// Typed access to YAML files with errors that name the file, the line and
// the dotted path of the field (DESIGN.md "Conventions": the CLI prints one
// line naming what is wrong). Every key read is recorded, so that unknown
// keys (typos) can be reported instead of silently ignored.
#ifndef LIMBNAV_IO_YAML_READER_H_
#define LIMBNAV_IO_YAML_READER_H_

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace limbnav {

class YamlNode {
 public:
  // Parses text; `source` (a file name or "<embedded default>") prefixes
  // every error. Throws limbnav::Error on a syntax error.
  static YamlNode Parse(const std::string& text, const std::string& source);
  static YamlNode LoadFile(const std::string& path);

  bool Has(const std::string& key) const;
  // A required child; Error "source:line: path.key: missing" otherwise.
  YamlNode Child(const std::string& key) const;

  // Required scalars. Errors name the field and what was expected.
  double GetDouble(const std::string& key) const;
  int GetInt(const std::string& key) const;
  // A non-negative integer up to 2^64 - 1 (seeds).
  uint64_t GetUint64(const std::string& key) const;
  bool GetBool(const std::string& key) const;
  std::string GetString(const std::string& key) const;
  std::vector<double> GetDoubleList(const std::string& key) const;
  // A unit quaternion written [w, x, y, z] (norm within 1e-6 of 1). One
  // within 1e-14 is kept as read, so that a file written with 17 digits
  // reads back bit for bit (normalising again moved the last digit: the
  // scenario fuzz target found it); others are normalised.
  Eigen::Quaterniond GetUnitQuaternion(const std::string& key) const;

  // Optional scalars: the default when absent, an Error when present but of
  // the wrong type.
  double GetDouble(const std::string& key, double fallback) const;
  int GetInt(const std::string& key, int fallback) const;
  uint64_t GetUint64(const std::string& key, uint64_t fallback) const;
  bool GetBool(const std::string& key, bool fallback) const;
  std::string GetString(const std::string& key,
                        const std::string& fallback) const;

  // A value that must be positive (> 0) / non-negative (>= 0).
  double GetPositive(const std::string& key) const;
  double GetPositive(const std::string& key, double fallback) const;
  double GetNonNegative(const std::string& key, double fallback) const;

  // Throws an Error naming the first key of this mapping that was never
  // read (a misspelt or unsupported option).
  void RequireAllKeysUsed() const;

  // "source:line: path.key" for messages about a field of this node.
  std::string Where(const std::string& key) const;
  const std::string& path() const { return path_; }
  const YAML::Node& raw() const { return node_; }

 private:
  YamlNode(YAML::Node node,
           std::shared_ptr<const std::string> source,
           std::string path);
  YAML::Node Scalar(const std::string& key) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> source_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> used_;
};

}  // namespace limbnav

#endif  // LIMBNAV_IO_YAML_READER_H_
