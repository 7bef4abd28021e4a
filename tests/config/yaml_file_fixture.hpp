#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "daemon/config/yaml_reader.hpp"

// Writes YAML snippets to files of their own and checks that a loader's ConfigError names the file, the
// line and the key.
namespace cellguard::config::testing {

inline std::string write_yaml(const std::string& name, const std::string& text) {
  const std::filesystem::path path = std::filesystem::path(::testing::TempDir()) / name;
  std::ofstream(path) << text;
  return path.string();
}

// The 1-based line of the first line of `text` that contains `marker`, 0 if none.
inline int line_of(const std::string& text, const std::string& marker) {
  int line = 1;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string row = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (row.find(marker) != std::string::npos) return line;
    if (end == std::string::npos) break;
    start = end + 1;
    ++line;
  }
  return 0;
}

inline std::string config_error_of(const std::function<void()>& load) {
  try {
    load();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// A test name from a file or case name ("pick-and-place" -> "pick_and_place").
inline std::string identifier(std::string name) {
  for (char& ch : name) {
    if (ch == '-') ch = '_';
  }
  return name;
}

}  // namespace cellguard::config::testing
