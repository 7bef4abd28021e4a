#pragma once
// One person of a scenario over time: where they walk, which way they face, what their hands do (hang,
// hold the board, reach for a target) and so which solids they occupy at a time t.

#include <vector>

#include "drivers/simcell/scenario.hpp"
#include "drivers/simcell/waypoint_path.hpp"

namespace cellguard::simcell {

class PersonTrack {
 public:
  // Throws std::invalid_argument for an invalid path.
  explicit PersonTrack(const PersonSpec& spec);

  PersonPose pose(double t) const noexcept;
  void capsules(const PersonPose& pose, PersonCapsules& out) const noexcept;
  bool has_board() const noexcept { return has_board_; }
  // The carried board at the pose (meaningful when has_board()).
  BoxShape board(const PersonPose& pose) const noexcept;

  const PersonDimensions& dimensions() const noexcept { return dims_; }
  const WaypointPath& path() const noexcept { return path_; }

 private:
  Eigen::Vector2d heading(double t, const Eigen::Vector2d& position) const noexcept;
  Vector3 rest_hand(const PersonPose& pose, Arm arm) const noexcept;

  PersonDimensions dims_;
  WaypointPath path_;
  Facing facing_;
  Eigen::Vector2d fixed_heading_;
  bool has_board_;
  BoardSpec board_;
  std::vector<ReachSpec> reaches_;
};

// Fraction (0..1) of a reach's extension at time t.
double reach_extension(const ReachSpec& reach, double t) noexcept;

}  // namespace cellguard::simcell
