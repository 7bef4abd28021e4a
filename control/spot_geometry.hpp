#pragma once

#include <string>
#include <vector>

#include "control/kinematics.hpp"
#include "control/types.hpp"

// The spots of the distributed distance sensor: where each one sits on the robot and where it looks.
namespace cellguard::control {

inline constexpr int kMaxSpots = 32;

struct Spot {
  int id = 0;                                       // as printed on the robot and in logs
  int frame = 0;                                    // frame (link) carrying the spot
  Transform frame_to_spot = Transform::Identity();  // z axis = measuring direction
  int channel = 0;                                  // DAQ analog input channel
  std::string calibration;                          // calibration table file; empty: the nominal table
};

struct SpotTable {
  std::vector<Spot> spots;  // at most kMaxSpots
};

// Eq. (7): the detected point in the base frame for a reading of `distance` metres.
inline Vector3 reconstruct_point(const KinematicsData& data, const Spot& spot, double distance) {
  return data.frame[spot.frame] * (spot.frame_to_spot * Vector3(0.0, 0.0, distance));
}

// Spot origin and measuring direction in the base frame.
inline Vector3 spot_origin(const KinematicsData& data, const Spot& spot) {
  return data.frame[spot.frame] * spot.frame_to_spot.translation();
}
inline Vector3 spot_direction(const KinematicsData& data, const Spot& spot) {
  return data.frame[spot.frame].linear() * spot.frame_to_spot.linear().col(2);
}

}  // namespace cellguard::control
