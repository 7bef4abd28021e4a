#pragma once
// A spot's calibration: distance against 1/V at up to kMaxPoints nodes, monotone, interpolated linearly in
// 1/V. The storage is a fixed-size array so that the real-time processor can hold tables by value.

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>

namespace cellguard::sensing {

// One node of a calibration table: the voltage the spot gives for an obstacle at distance_m.
struct CalibrationPoint {
  double distance_m = 0.0;
  double volts = 0.0;
};

// What is wrong with a candidate table: the offending point (or the whole table when index is empty), the
// field
// ("distance_m", "volts" or "points") and a sentence that says why.
struct TableDefect {
  std::optional<std::size_t> index;
  std::string field;
  std::string message;
};

// Limits on a single node; outside them a value is a typo or a unit error (cm for m, mV for V).
inline constexpr double kMaxTableDistanceM = 3.0;
inline constexpr double kMaxTableVolts = 5.5;

// Returns the first defect of points as a table, or nothing when they form a valid one: at least kMinPoints
// and at most kMaxPoints nodes, finite values within (0, kMaxTableDistanceM] m and (0, kMaxTableVolts] V,
// distance strictly increasing and voltage strictly decreasing (so 1/V strictly increases with distance).
std::optional<TableDefect> find_table_defect(std::span<const CalibrationPoint> points);

class CalibrationTable {
 public:
  static constexpr std::size_t kMinPoints = 10;
  static constexpr std::size_t kMaxPoints = 128;

  // Throws std::invalid_argument with the first defect when points do not form a valid table.
  explicit CalibrationTable(std::span<const CalibrationPoint> points);

  // Distance for a voltage, interpolated linearly in 1/V (the Sharp output is close to proportional to
  // 1/distance, so distance is close to linear in 1/V). Clamped to [near_distance_m, far_distance_m]; callers
  // classify voltages outside [far_volts, near_volts] themselves. volts must be > 0.
  double distance_at(double volts) const noexcept;

  // Voltage for a distance, the inverse of distance_at on the same segments; clamped at the table ends.
  double volts_at(double distance_m) const noexcept;

  std::size_t size() const noexcept { return size_; }
  CalibrationPoint point(std::size_t i) const noexcept { return {distance_m_[i], 1.0 / inverse_volts_[i]}; }
  double near_distance_m() const noexcept { return distance_m_[0]; }
  double far_distance_m() const noexcept { return distance_m_[size_ - 1]; }
  double near_volts() const noexcept { return 1.0 / inverse_volts_[0]; }
  double far_volts() const noexcept { return 1.0 / inverse_volts_[size_ - 1]; }

 private:
  std::array<double, kMaxPoints> inverse_volts_{};  // strictly increasing
  std::array<double, kMaxPoints> distance_m_{};     // strictly increasing
  std::size_t size_ = 0;
};

}  // namespace cellguard::sensing
