#pragma once
// A person's walk: stand at the first waypoint until the start time, then walk straight to each following
// waypoint at the leg's speed, wait there for its pause, and stay at the last one.

#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace cellguard::simcell {

struct Waypoint {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // floor position, base frame (m)
  double speed_mps = 0.0;                        // of the leg that ends here; 0: the path's speed
  double pause_s = 0.0;                          // wait here after arriving
};

struct PathSpec {
  double start_s = 0.0;             // leaves the first waypoint (after its pause) at this time
  double speed_mps = 1.0;           // walking speed for legs without their own
  std::vector<Waypoint> waypoints;  // at least one
};

class WaypointPath {
 public:
  // Throws std::invalid_argument for an empty path or a speed that is not > 0.
  explicit WaypointPath(const PathSpec& spec);

  Eigen::Vector2d position(double t) const noexcept;
  // Unit direction of the leg being walked at t; while standing, that of the last leg walked (before the
  // first leg, that of the first one). Zero when no leg has a length.
  Eigen::Vector2d walking_direction(double t) const noexcept;

  std::size_t size() const noexcept { return points_.size(); }
  double arrival_s(std::size_t i) const noexcept { return arrival_[i]; }
  double departure_s(std::size_t i) const noexcept { return departure_[i]; }
  double end_s() const noexcept { return arrival_.back(); }

 private:
  std::size_t leg_at(double t) const noexcept;  // index of the waypoint the person last left

  std::vector<Eigen::Vector2d> points_;
  std::vector<double> arrival_;             // time of reaching waypoint i (start for the first one)
  std::vector<double> departure_;           // time of leaving waypoint i (arrival + pause)
  std::vector<Eigen::Vector2d> direction_;  // of the leg ending at i (unit or zero)
};

}  // namespace cellguard::simcell
