#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>
#include <vector>

// Structural comparison of two parsed YAML documents, restricted to key paths. A key path is a dotted
// list of map keys, each optionally followed by [N] (one entry of a list) or [*] (every entry, and the
// list's length): "robot", "daemon.link", "spots[*].channel". Scalars are equal when their text is equal
// or when both are numbers of equal value ("0.2" and "0.20"). Neither document is modified.
namespace cellguard::supervisor {

struct YamlDifference {
  std::string key;  // the most specific differing key, e.g. "robot.urdf" or "spots[3].channel"
  int line = 0;     // 1-based line in the new document (of the nearest existing node), 0 when unknown
  std::string why;  // "changed from '0.2' to '0.3'", "added", "removed", "has 19 entries, was 20"
};

// Every difference under the given key paths, in document order, at most max_differences. A key path
// absent from both documents is equal. Throws std::invalid_argument for a malformed key path.
std::vector<YamlDifference> compare_yaml(const YAML::Node& old_document, const YAML::Node& new_document,
                                         const std::vector<std::string>& key_paths,
                                         std::size_t max_differences = 64);

// Every difference between two whole documents.
std::vector<YamlDifference> compare_yaml(const YAML::Node& old_document, const YAML::Node& new_document,
                                         std::size_t max_differences = 64);

// "file:line: key: why" ("file: key: why" when the line is unknown).
std::string describe(const YamlDifference& difference, const std::string& file);

}  // namespace cellguard::supervisor
