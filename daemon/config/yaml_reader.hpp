#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

// Strict reading of YAML configuration: every error names the file, the line and the key, and keys that
// the reader does not know are errors too (a typo must not silently fall back to a default).
namespace cellguard::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A YAML node with the file it came from and its key path, for messages like
// "cellguard.yaml:12: danger_field.static_gain: must be >= 0".
class YamlNode {
 public:
  YamlNode(YAML::Node node, std::string file, std::string path);

  // Loads a file; throws ConfigError when it is missing or not valid YAML.
  static YamlNode load_file(const std::string& file);

  [[noreturn]] void fail(const std::string& message) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  int line() const;  // 1-based, 0 when unknown

  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool has(const std::string& key) const;
  YamlNode operator[](const std::string& key) const;  // must exist
  YamlNode at(std::size_t index) const;
  std::size_t size() const;

  // Refuses keys other than these (the node must be a map).
  void expect_keys(std::initializer_list<const char*> allowed) const;

  double as_double() const;
  double as_double_in(double lo, double hi) const;  // inclusive range
  int as_int() const;
  int as_int_in(int lo, int hi) const;
  bool as_bool() const;
  std::string as_string() const;
  std::vector<double> as_doubles(std::size_t expected_size) const;  // 0: any size
  std::vector<std::string> as_strings() const;

  double get_double(const std::string& key, double fallback) const;
  bool get_bool(const std::string& key, bool fallback) const;
  std::string get_string(const std::string& key, const std::string& fallback) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
};

}  // namespace cellguard::config
