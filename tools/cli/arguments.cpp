#include "tools/cli/arguments.hpp"

#include <fstream>
#include <sstream>

#include <charconv>
#include <cmath>

namespace cellguard::tools {

std::vector<double> parse_numbers(const std::string& text, std::size_t count, const std::string& what) {
  std::vector<double> values;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = text.find(',', begin);
    const std::string item = text.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    double value = 0.0;
    const char* first = item.data();
    const char* last = item.data() + item.size();
    if (!item.empty() && *first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (item.empty() || ec != std::errc() || ptr != last || !std::isfinite(value)) {
      throw UsageError(what + ": '" + item + "' is not a number");
    }
    values.push_back(value);
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  if (values.size() != count) {
    throw UsageError(what + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                     std::to_string(values.size()));
  }
  return values;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace cellguard::tools
