#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "control/kinematics.hpp"
#include "control/types.hpp"

// The spots of the distributed distance sensor: where each one sits on the robot and where it looks.
namespace cellguard::control {

// Two PCI-6071E boards read single-ended: 2 x 64 channels (docs/daq.md, "Wiring").
inline constexpr int kMaxSpots = 128;

struct Spot {
  int id = 0;                                       // as printed on the robot and in logs
  int frame = 0;                                    // frame (link) carrying the spot
  Transform frame_to_spot = Transform::Identity();  // z axis = measuring direction
  int channel = 0;                                  // analog input channel of its board
  int device = 0;                                   // its board: index into daemon.daq.devices
  std::string calibration;                          // calibration table file; empty: the nominal table
};

struct SpotTable {
  std::vector<Spot> spots;  // at most kMaxSpots

  // The id of the spot at table position `index` (what a person reads, never the position); -1 for none.
  int id_at(int index) const noexcept {
    return index >= 0 && static_cast<std::size_t>(index) < spots.size()
               ? spots[static_cast<std::size_t>(index)].id
               : -1;
  }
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
