#include "control/detection.hpp"

#include <algorithm>

namespace cellguard::control {

void evaluate_detections(const CellModel& cell, const KinematicsData& data, const WireSegments& segments,
                         std::span<const SpotDistance> readings, DetectionResult& out) {
  const DetectionParams& params = cell.detection;
  out.count = 0;
  out.cdf_n = 0.0;
  out.cdf_n_spot = -1;
  out.faults = 0;
  for (Vector3& v : out.link_vector) v.setZero();

  const int n = std::min<int>(static_cast<int>(readings.size()), static_cast<int>(cell.spots.spots.size()));
  for (int i = 0; i < n; ++i) {
    const Spot& spot = cell.spots.spots[i];
    const SpotDistance& reading = readings[i];
    double distance = 0.0;
    bool forced = false;
    switch (reading.kind) {
      case ReadingKind::kFault:
        out.fate[i] = PointFate::kFault;
        ++out.faults;
        continue;
      case ReadingKind::kNothingInRange:
        out.fate[i] = PointFate::kNoReading;
        continue;
      case ReadingKind::kMinimumRange:
        distance = params.d_min;
        forced = true;
        break;
      case ReadingKind::kValid:
        // A NaN distance is not "far": treat it as a fault.
        if (!(reading.distance >= 0.0)) {
          out.fate[i] = PointFate::kFault;
          ++out.faults;
          continue;
        }
        forced = reading.distance < params.d_min;
        distance = forced ? params.d_min : reading.distance;
        break;
    }
    const Vector3 position = reconstruct_point(data, spot, distance);
    if (!forced) {
      const bool on_obstacle = std::any_of(cell.obstacles.begin(), cell.obstacles.end(), [&](const auto& o) {
        return contains(o, position, params.obstacle_tolerance);
      });
      if (on_obstacle) {
        out.fate[i] = PointFate::kKnownObstacle;
        continue;
      }
      if (on_robot(cell.robot, data, position, params.self_margin)) {
        out.fate[i] = PointFate::kSelf;
        continue;
      }
    }
    out.fate[i] = PointFate::kCounted;
    DetectedPoint& p = out.point[out.count++];
    p.spot = i;
    p.frame = spot.frame;
    p.position = position;
    p.forced = forced;
    p.field = danger_field(segments.view(), position, params.gains);
    out.link_vector[spot.frame] += p.field.vector;
    const double magnitude = p.field.vector.norm();
    if (magnitude > out.cdf_n) {
      out.cdf_n = magnitude;
      out.cdf_n_spot = i;
    }
  }
  // Spots without a reading this cycle (table longer than the frame) are faults, never "no obstacle".
  for (int i = n; i < static_cast<int>(cell.spots.spots.size()); ++i) {
    out.fate[i] = PointFate::kFault;
    ++out.faults;
  }
}

}  // namespace cellguard::control
