#include "drivers/simcell/waypoint_path.hpp"

#include <stdexcept>

namespace cellguard::simcell {

WaypointPath::WaypointPath(const PathSpec& spec) {
  if (spec.waypoints.empty()) {
    throw std::invalid_argument("a path needs at least one waypoint");
  }
  if (!(spec.speed_mps > 0.0)) {
    throw std::invalid_argument("path speed must be > 0");
  }
  const std::size_t n = spec.waypoints.size();
  points_.resize(n);
  arrival_.resize(n);
  departure_.resize(n);
  direction_.assign(n, Eigen::Vector2d::Zero());
  points_[0] = spec.waypoints[0].xy;
  arrival_[0] = spec.start_s;
  departure_[0] = spec.start_s + spec.waypoints[0].pause_s;
  for (std::size_t i = 1; i < n; ++i) {
    const Waypoint& w = spec.waypoints[i];
    const double speed = w.speed_mps > 0.0 ? w.speed_mps : spec.speed_mps;
    if (w.speed_mps < 0.0) {
      throw std::invalid_argument("waypoint speed must be > 0");
    }
    points_[i] = w.xy;
    const Eigen::Vector2d leg = w.xy - points_[i - 1];
    const double length = leg.norm();
    direction_[i] = length > 0.0 ? Eigen::Vector2d(leg / length) : direction_[i - 1];
    arrival_[i] = departure_[i - 1] + length / speed;
    departure_[i] = arrival_[i] + w.pause_s;
  }
  // Before the first leg the person already faces along it.
  for (std::size_t i = 1; i < n && direction_[0].isZero(); ++i) {
    direction_[0] = direction_[i];
  }
}

std::size_t WaypointPath::leg_at(double t) const noexcept {
  // Paths are short (a handful of waypoints): a linear scan is cheaper than a search.
  std::size_t i = 0;
  while (i + 1 < points_.size() && t >= departure_[i]) {
    ++i;
  }
  return i == 0 ? 0 : i - 1;
}

Eigen::Vector2d WaypointPath::position(double t) const noexcept {
  if (points_.size() == 1 || t <= departure_[0]) {
    return points_[0];
  }
  const std::size_t i = leg_at(t);
  const std::size_t next = i + 1;
  if (t >= arrival_[next]) {
    return points_[next];  // pausing there (or done)
  }
  const double duration = arrival_[next] - departure_[i];
  const double s = duration > 0.0 ? (t - departure_[i]) / duration : 1.0;
  return points_[i] + s * (points_[next] - points_[i]);
}

Eigen::Vector2d WaypointPath::walking_direction(double t) const noexcept {
  if (points_.size() == 1 || t <= departure_[0]) {
    return direction_[0];
  }
  return direction_[leg_at(t) + 1];
}

}  // namespace cellguard::simcell
