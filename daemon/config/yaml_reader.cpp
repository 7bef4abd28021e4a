#include "daemon/config/yaml_reader.hpp"

#include <cmath>
#include <filesystem>

namespace cellguard::config {

YamlNode::YamlNode(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

YamlNode YamlNode::load_file(const std::string& file) {
  if (!std::filesystem::exists(file)) throw ConfigError(file + ": file not found");
  try {
    return YamlNode(YAML::LoadFile(file), file, "");
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
}

int YamlNode::line() const {
  const YAML::Mark mark = node_.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

void YamlNode::fail(const std::string& message) const {
  std::string where = file_;
  if (line() > 0) where += ":" + std::to_string(line());
  throw ConfigError(where + ": " + (path_.empty() ? std::string("(top level)") : path_) + ": " + message);
}

bool YamlNode::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

YamlNode YamlNode::operator[](const std::string& key) const {
  if (!node_.IsMap()) fail("must be a map");
  const std::string child_path = path_.empty() ? key : path_ + "." + key;
  YAML::Node child = node_[key];
  if (!child) {
    std::string where = file_;
    if (line() > 0) where += ":" + std::to_string(line());
    throw ConfigError(where + ": " + child_path + ": missing");
  }
  return YamlNode(child, file_, child_path);
}

YamlNode YamlNode::at(std::size_t index) const {
  if (!node_.IsSequence()) fail("must be a list");
  if (index >= node_.size()) fail("index " + std::to_string(index) + " out of range");
  return YamlNode(node_[index], file_, path_ + "[" + std::to_string(index) + "]");
}

std::size_t YamlNode::size() const {
  if (!node_.IsSequence()) fail("must be a list");
  return node_.size();
}

void YamlNode::expect_keys(std::initializer_list<const char*> allowed) const {
  if (!node_.IsMap()) fail("must be a map");
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      YamlNode(entry.first, file_, path_.empty() ? key : path_ + "." + key)
          .fail("unknown key (expected one of: " + list + ")");
    }
  }
}

double YamlNode::as_double() const {
  if (!node_.IsScalar()) fail("must be a number");
  double value = 0.0;
  if (!YAML::convert<double>::decode(node_, value) || !std::isfinite(value)) {
    fail("'" + node_.Scalar() + "' is not a finite number");
  }
  return value;
}

double YamlNode::as_double_in(double lo, double hi) const {
  const double value = as_double();
  if (value < lo || value > hi) {
    fail(node_.Scalar() + " is out of range [" + YAML::Node(lo).as<std::string>() + ", " +
         YAML::Node(hi).as<std::string>() + "]");
  }
  return value;
}

int YamlNode::as_int() const {
  if (!node_.IsScalar()) fail("must be an integer");
  int value = 0;
  if (!YAML::convert<int>::decode(node_, value)) fail("'" + node_.Scalar() + "' is not an integer");
  return value;
}

int YamlNode::as_int_in(int lo, int hi) const {
  const int value = as_int();
  if (value < lo || value > hi) {
    fail(std::to_string(value) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return value;
}

bool YamlNode::as_bool() const {
  bool value = false;
  if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, value)) fail("must be true or false");
  return value;
}

std::string YamlNode::as_string() const {
  if (!node_.IsScalar()) fail("must be a string");
  return node_.Scalar();
}

std::vector<double> YamlNode::as_doubles(std::size_t expected_size) const {
  if (!node_.IsSequence()) fail("must be a list of numbers");
  if (expected_size != 0 && node_.size() != expected_size) {
    fail("must have " + std::to_string(expected_size) + " numbers, has " + std::to_string(node_.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).as_double());
  return out;
}

std::vector<std::string> YamlNode::as_strings() const {
  if (!node_.IsSequence()) fail("must be a list of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).as_string());
  return out;
}

double YamlNode::get_double(const std::string& key, double fallback) const {
  return has(key) ? (*this)[key].as_double() : fallback;
}
bool YamlNode::get_bool(const std::string& key, bool fallback) const {
  return has(key) ? (*this)[key].as_bool() : fallback;
}
std::string YamlNode::get_string(const std::string& key, const std::string& fallback) const {
  return has(key) ? (*this)[key].as_string() : fallback;
}

}  // namespace cellguard::config
