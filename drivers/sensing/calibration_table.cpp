#include "drivers/sensing/calibration_table.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cellguard::sensing {
namespace {

std::string describe(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

}  // namespace

std::optional<TableDefect> find_table_defect(std::span<const CalibrationPoint> points) {
  if (points.size() < CalibrationTable::kMinPoints) {
    return TableDefect{std::nullopt, "points",
                       "has " + std::to_string(points.size()) +
                           " points; a calibration table needs at least " +
                           std::to_string(CalibrationTable::kMinPoints)};
  }
  if (points.size() > CalibrationTable::kMaxPoints) {
    return TableDefect{std::nullopt, "points",
                       "has " + std::to_string(points.size()) + " points; at most " +
                           std::to_string(CalibrationTable::kMaxPoints) + " are supported"};
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const CalibrationPoint& p = points[i];
    if (!std::isfinite(p.distance_m) || p.distance_m <= 0.0 || p.distance_m > kMaxTableDistanceM) {
      return TableDefect{i, "distance_m",
                         describe(p.distance_m) + " is not a distance in metres within (0, " +
                             describe(kMaxTableDistanceM) + "]"};
    }
    if (!std::isfinite(p.volts) || p.volts <= 0.0 || p.volts > kMaxTableVolts) {
      return TableDefect{
          i, "volts",
          describe(p.volts) + " is not a voltage in volts within (0, " + describe(kMaxTableVolts) + "]"};
    }
    if (i == 0) {
      continue;
    }
    const CalibrationPoint& prev = points[i - 1];
    if (!(p.distance_m > prev.distance_m)) {
      return TableDefect{i, "distance_m",
                         describe(p.distance_m) + " m does not increase from the previous point's " +
                             describe(prev.distance_m) + " m; points must be listed by increasing distance"};
    }
    if (!(p.volts < prev.volts)) {
      return TableDefect{i, "volts",
                         describe(p.volts) + " V is not below the previous point's " + describe(prev.volts) +
                             " V; the table is not monotone (voltage must fall as distance grows)"};
    }
  }
  return std::nullopt;
}

CalibrationTable::CalibrationTable(std::span<const CalibrationPoint> points) {
  if (const auto defect = find_table_defect(points)) {
    std::string where = defect->index ? "point " + std::to_string(*defect->index) + " " : std::string{};
    throw std::invalid_argument("calibration table: " + where + defect->field + ": " + defect->message);
  }
  size_ = points.size();
  for (std::size_t i = 0; i < size_; ++i) {
    inverse_volts_[i] = 1.0 / points[i].volts;
    distance_m_[i] = points[i].distance_m;
  }
}

double CalibrationTable::distance_at(double volts) const noexcept {
  const double x = 1.0 / volts;
  if (!(x > inverse_volts_[0])) {
    return distance_m_[0];
  }
  if (!(x < inverse_volts_[size_ - 1])) {
    return distance_m_[size_ - 1];
  }
  // Binary search for the segment [lo, lo + 1] with inverse_volts_[lo] < x <= inverse_volts_[lo + 1].
  std::size_t lo = 0;
  std::size_t hi = size_ - 1;
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (inverse_volts_[mid] < x) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double t = (x - inverse_volts_[lo]) / (inverse_volts_[hi] - inverse_volts_[lo]);
  return distance_m_[lo] + t * (distance_m_[hi] - distance_m_[lo]);
}

double CalibrationTable::volts_at(double distance_m) const noexcept {
  if (!(distance_m > distance_m_[0])) {
    return 1.0 / inverse_volts_[0];
  }
  if (!(distance_m < distance_m_[size_ - 1])) {
    return 1.0 / inverse_volts_[size_ - 1];
  }
  std::size_t lo = 0;
  std::size_t hi = size_ - 1;
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (distance_m_[mid] < distance_m) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double t = (distance_m - distance_m_[lo]) / (distance_m_[hi] - distance_m_[lo]);
  return 1.0 / (inverse_volts_[lo] + t * (inverse_volts_[hi] - inverse_volts_[lo]));
}

}  // namespace cellguard::sensing
