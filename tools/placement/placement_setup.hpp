#pragma once

#include <string>
#include <vector>

#include "drivers/simcell/person_model.hpp"

// The placement problem's set-up (config/placement/irb140.yaml): the surface regions that may carry a spot
// and the region of the workspace where the person of the Monte Carlo samples stands.
namespace cellguard::placement {

enum class RegionSurface {
  kSide,  // the cylindrical side of a link's capsule
  kEndA,  // the hemispherical cap at the capsule's first end (a sphere: its half towards -axis)
  kEndB,  // the cap at the second end
};

// A grid of candidate nodes on one capsule of a link, each looking along the surface normal tilted by
// each of `tilts_rad` towards the capsule's axis direction a -> b.
struct NodeRegion {
  std::string link;
  RegionSurface surface = RegionSurface::kSide;
  double spacing_m = 0.06;  // between neighbouring nodes, along the axis and around it
  std::vector<double> tilts_rad{0.0};
  bool stagger = false;  // every other ring turned by half a step (docs/placement.md)
};

// The person: position of the body's centre uniform over an annulus sector around the base axis, heading
// uniform, stature uniform; arms hanging (the simulated cell's dummy). In a share `reach` of the samples
// the person instead faces the tool and reaches for it with one arm (as people do at the tables). In a
// share `close_reach` a hand is held near the robot instead: a gap of close_gap from a random point of a
// link beyond the column (or of close_links), the person standing where the arm reaches it. Such a close
// approach counts as detected only by a beam that meets the person within close_seen_within of the robot's
// surface: a torso seen 0.6 m away while the hand is at the wrist does not raise the level
// (docs/placement.md).
struct PersonRegion {
  double radius_min_m = 0.45;
  double radius_max_m = 1.05;
  double azimuth_min_rad = -3.141592653589793;
  double azimuth_max_rad = 3.141592653589793;
  double stature_min_m = simcell::kMinStature;
  double stature_max_m = simcell::kMaxStature;
  double reach = 0.0;
  double close_reach = 0.0;
  double close_gap_min_m = 0.03;
  double close_gap_max_m = 0.25;
  double close_seen_within_m = 0.45;
  std::vector<std::string>
      close_links;  // links whose capsules the close targets are near; empty: beyond the column
};

struct PlacementSetup {
  double standoff_m = 0.005;  // a node sits this far outside its capsule (the sensor's housing)
  std::vector<NodeRegion> regions;
  PersonRegion person;
};

// Throws config::ConfigError naming the file, line and key.
PlacementSetup load_placement_setup(const std::string& path);

}  // namespace cellguard::placement
