#pragma once

#include <cstdint>
#include <vector>

#include "control/beam_model.hpp"
#include "control/danger_field.hpp"
#include "control/point_filters.hpp"
#include "control/robot_model.hpp"
#include "control/spot_geometry.hpp"
#include "control/wire_model.hpp"

// Everything the control layer knows about the cell, built once from the configuration.
namespace cellguard::control {

// How readings are told from the cell (detection.mode).
enum class DetectionMode : std::uint8_t {
  kModel,  // the cell model's expected range along each beam (default)
  kPaper,  // the paper's point filter: the reconstructed point against hulls and capsules
};

struct DetectionParams {
  // Readings below this distance, and readings in the sensor's fold-back zone, count as a detection at
  // d_min unless the cell model expects the robot or a fixture there (paper, Sec. II-B).
  double d_min = 0.20;
  // Beyond this nothing counts as detected (the paper used 20-80 cm); the sensing layer reports "nothing in
  // range" there.
  double max_range = 0.80;
  DetectionMode mode = DetectionMode::kModel;
  // Model mode: a reading is explained by the expected range when it lies within
  // k_sigma * sqrt(sigma_reading^2 + model_sigma^2) of it (docs/sensing.md, "The cell model").
  double k_sigma = 3.0;
  double model_sigma = 0.01;  // m: the model's own uncertainty (spot poses, fixture positions, envelopes)
  // s: how old a reading's value can be when the controller gets it (a sensor update, 47.9 ms at most, the
  // median's scan and the hand-off): a reading is the blocker the model expected within d_min at any cycle
  // within it (docs/sensing.md, "The cell model").
  double reading_lag = 0.060;
  // Model mode: after a person counted at d_min (a reading below it, or an unexplained jump), the spot's
  // later person readings up to this range still count at d_min: nearer than the curve's peak a body reads
  // 0.3-0.6 m, so a steady reading there may be the same body, closer. Released by "nothing in range", a
  // reading beyond this range or one the model explains (docs/sensing.md, "Fold-back suspicion"). 0: off
  // (the built-in default, so that logs recorded without the key replay as they ran).
  double fold_back_range = 0.0;
  // Model mode, with fold_back_range: a suspect spot whose reading rose from 0.30 m on and then went
  // straight to "nothing in range", the robot standing still, may have a hand on it (at contact a Sharp spot
  // reads like an empty beam); it counts at d_min, forced, while another spot counts a person within 1 m of
  // it (docs/sensing.md, "Covered spots"). Off by default, so that logs recorded without the key replay as
  // they ran.
  bool covered_hold = false;
  BeamParams beam;
  // The uncertainty of a reading (sensing::SensingConfig): voltage noise through the calibration's slope
  // and the calibration's relative error.
  double range_noise_v = 0.005;
  double calibration_error = 0.02;
  // Paper mode: the point filter.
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
