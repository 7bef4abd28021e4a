#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "control/cell_model.hpp"

// Steps 2-3 of the control cycle (DESIGN.md section 4): from spot readings to detected points, the danger
// field at each of them, the per-link sums of eq. (8) and CDF_n of eq. (19).
namespace cellguard::control {

enum class ReadingKind : std::uint8_t {
  kValid,           // a distance in range
  kNothingInRange,  // beyond the sensor's maximum: no obstacle seen by this spot
  kMinimumRange,    // too close to measure (fold-back zone): counts as a detection at d_min
  kFault,           // not usable; handled by the safety override, never read as "nothing in range"
};

struct SpotDistance {
  ReadingKind kind = ReadingKind::kFault;
  double distance = 0.0;  // m, meaningful for kValid
};

enum class PointFate : std::uint8_t {
  kCounted,        // enters the danger field
  kKnownObstacle,  // inside a known obstacle's hull
  kSelf,           // on the robot itself
  kNoReading,      // nothing in range
  kFault,          // faulty reading (no point)
};

struct DetectedPoint {
  int spot = 0;   // index into the spot table
  int frame = 0;  // link carrying the spot
  Vector3 position = Vector3::Zero();
  FieldSample field;
  bool forced = false;  // below d_min or in the fold-back zone
};

struct DetectionResult {
  std::array<DetectedPoint, kMaxSpots> point{};  // the counted points, [0, count)
  int count = 0;
  std::array<PointFate, kMaxSpots> fate{};        // per spot
  std::array<Vector3, kNumFrames> link_vector{};  // eq. (8): sum of CDF vectors of the points per link
  double cdf_n = 0.0;                             // eq. (19): max over points of |CDF vector|
  int cdf_n_spot = -1;                            // spot index attaining cdf_n (-1: none)
  int faults = 0;
};

// Allocation-free. `readings` has one entry per spot of the cell's table.
void evaluate_detections(const CellModel& cell, const KinematicsData& data, const WireSegments& segments,
                         std::span<const SpotDistance> readings, DetectionResult& out);

}  // namespace cellguard::control
