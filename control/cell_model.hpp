#pragma once

#include <vector>

#include "control/danger_field.hpp"
#include "control/point_filters.hpp"
#include "control/robot_model.hpp"
#include "control/spot_geometry.hpp"
#include "control/wire_model.hpp"

// Everything the control layer knows about the cell, built once from the configuration.
namespace cellguard::control {

struct DetectionParams {
  // Readings below this distance, and readings in the sensor's fold-back zone, always count as a detection
  // at d_min: they are never filtered as known obstacle or self-detection (paper, Sec. II-B).
  double d_min = 0.20;
  double self_margin = 0.03;         // m added to the robot's capsules for self-detection
  double obstacle_tolerance = 0.01;  // m around known obstacles' hulls
  DangerFieldGains gains;
};

struct CellModel {
  RobotModel robot;
  WireModel wire;
  SpotTable spots;
  std::vector<ConvexPolytope> obstacles;
  DetectionParams detection;
};

}  // namespace cellguard::control
