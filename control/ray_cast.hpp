#pragma once

#include <limits>
#include <span>

#include "control/types.hpp"

// Ray casting against convex solids: the cell model's expected range of a spot's beam (control layer) and
// the simulated cell's true range (drivers/simcell) use the same functions. Each returns the ray parameter
// t (metres along a unit direction) of the first point of the solid on the ray: 0 when the origin is
// inside or on the solid, kNoHit when the ray misses it. A ray that only grazes a solid hits.
namespace cellguard::control {

inline constexpr double kNoHit = std::numeric_limits<double>::infinity();

struct Ray {
  Vector3 origin = Vector3::Zero();
  Vector3 direction = Vector3::UnitZ();  // unit
};

double ray_sphere(const Ray& ray, const Vector3& centre, double radius) noexcept;

// The capsule of `radius` around the segment a-b (a sphere when a == b).
double ray_capsule(const Ray& ray, const Vector3& a, const Vector3& b, double radius) noexcept;

// The intersection of the half-spaces n.x + offset <= 0 (n unit, outwards) given as (n_x, n_y, n_z,
// offset). No planes: nothing is hit.
double ray_halfspaces(const Ray& ray, std::span<const Eigen::Vector4d> planes) noexcept;

}  // namespace cellguard::control
