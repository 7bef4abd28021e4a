#include "tools/placement/report.hpp"

#include <algorithm>
#include <boost/math/distributions/beta.hpp>
#include <cstdio>
#include <filesystem>

namespace cellguard::placement {

std::array<double, 2> clopper_pearson(int detected, int samples, double level) {
  const double alpha = 1.0 - level;
  const double k = detected;
  const double n = samples;
  const double low =
      detected == 0 ? 0.0
                    : boost::math::quantile(boost::math::beta_distribution<>(k, n - k + 1.0), alpha / 2.0);
  const double high =
      detected == samples
          ? 1.0
          : boost::math::quantile(boost::math::beta_distribution<>(k + 1.0, n - k), 1.0 - alpha / 2.0);
  return {low, high};
}

namespace {

constexpr int kBoardInputs = 64;  // single-ended inputs of one PCI-6071E

// Exact zeros print as 0, not -0.
std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4f", value == 0.0 ? 0.0 : value);
  std::string text = buffer;
  while (text.back() == '0') text.pop_back();
  if (text.back() == '.') text.pop_back();
  return text == "-0" ? "0" : text;
}

std::string vector_text(const control::Vector3& v) {
  return "[" + number(v.x()) + ", " + number(v.y()) + ", " + number(v.z()) + "]";
}

}  // namespace

std::string spot_table_yaml(const control::RobotModel& robot, const std::vector<control::Spot>& spots,
                            const std::vector<std::string>& header, std::size_t kept) {
  std::string out;
  for (const std::string& line : header) out += line.empty() ? "#\n" : "# " + line + "\n";
  out += "format: cellguard-spots/1\nspots:\n";
  int next_id = 1;
  // Channels count on across the boards, 64 single-ended inputs each (board = channel / 64).
  int next_channel = 0;
  for (std::size_t i = 0; i < kept && i < spots.size(); ++i) {
    next_id = std::max(next_id, spots[i].id + 1);
    next_channel = std::max(next_channel, spots[i].device * kBoardInputs + spots[i].channel + 1);
  }
  for (std::size_t i = 0; i < spots.size(); ++i) {
    const control::Spot& spot = spots[i];
    const bool keep = i < kept;
    // A kept calibration was resolved against the kept table's folder: written absolute, it resolves from
    // wherever the new table lies.
    const std::string calibration =
        keep && !spot.calibration.empty() ? std::filesystem::absolute(spot.calibration).string() : "nominal";
    const int channel = keep ? spot.device * kBoardInputs + spot.channel : next_channel++;
    out += "  - {id: " + std::to_string(keep ? spot.id : next_id++) +
           ", link: " + robot.frame_names[static_cast<std::size_t>(spot.frame)] +
           ", xyz: " + vector_text(spot.frame_to_spot.translation()) +
           ", direction: " + vector_text(spot.frame_to_spot.linear().col(2)) +
           ", channel: " + std::to_string(channel % kBoardInputs) +
           (channel >= kBoardInputs ? ", device: " + std::to_string(channel / kBoardInputs) : std::string()) +
           ", calibration: " + calibration + "}\n";
  }
  return out;
}

}  // namespace cellguard::placement
