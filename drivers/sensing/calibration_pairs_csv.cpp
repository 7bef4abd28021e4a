#include "drivers/sensing/calibration_pairs_csv.hpp"

#include <cmath>
#include <cstdlib>
#include <optional>

#include "drivers/sensing/calibration_table.hpp"

namespace cellguard::sensing {
namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) {
    return {};
  }
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

// Parses a whole field as a double; strtod rather than streams so that "1.2x" is refused, not read as 1.2.
std::optional<double> parse_number(const std::string& field) {
  const std::string text = trim(field);
  if (text.empty()) {
    return std::nullopt;
  }
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) {
    return std::nullopt;
  }
  return value;
}

}  // namespace

std::vector<MeasuredPair> parse_pairs_csv(std::istream& in, const std::string& source_name) {
  return read_pairs_csv(in, source_name).pairs;
}

PairsCsv read_pairs_csv(std::istream& in, const std::string& source_name) {
  PairsCsv file;
  std::vector<MeasuredPair>& pairs = file.pairs;
  bool& seen_header = file.has_header;
  bool& volts_first = file.volts_first;  // the header's column order
  int line_number = 0;
  for (std::string raw; std::getline(in, raw);) {
    ++line_number;
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') {
      continue;
    }
    const auto where = [&] { return source_name + ":" + std::to_string(line_number) + ": "; };
    const auto comma = line.find(',');
    if (comma == std::string::npos || line.find(',', comma + 1) != std::string::npos) {
      throw PairsFileError(where() + "expected two fields 'distance_m,volts', got '" + line + "'");
    }
    const std::string first = trim(line.substr(0, comma));
    const std::string second = trim(line.substr(comma + 1));
    if (!seen_header) {
      // Both columns hold plausible numbers either way round, so the header decides which is which.
      if (first == "distance_m" && second == "volts") {
        volts_first = false;
      } else if (first == "volts" && second == "distance_m") {
        volts_first = true;
      } else {
        throw PairsFileError(where() +
                             "the first row must be the header 'distance_m,volts' (or "
                             "'volts,distance_m'), got '" +
                             line + "'");
      }
      seen_header = true;
      continue;
    }
    const std::string& distance_text = volts_first ? second : first;
    const std::string& volts_text = volts_first ? first : second;
    const auto distance = parse_number(distance_text);
    const auto volts = parse_number(volts_text);
    if (!distance || !volts) {
      throw PairsFileError(where() + "'" + line + "' is not two numbers");
    }
    if (!std::isfinite(*distance) || *distance <= 0.0 || *distance > kMaxTableDistanceM) {
      throw PairsFileError(where() + "distance " + distance_text +
                           " is not a distance in metres within (0, 3]");
    }
    if (!std::isfinite(*volts) || *volts <= 0.0 || *volts > kMaxTableVolts) {
      throw PairsFileError(where() + "voltage " + volts_text + " is not a voltage in volts within (0, 5.5]");
    }
    pairs.push_back({*distance, *volts, line_number});
  }
  if (in.bad()) {
    throw PairsFileError(source_name + ": read error");
  }
  return file;
}

}  // namespace cellguard::sensing
