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

// The same in parts, for many rays against the same capsules (the rays of a beam share their origin): the
// capsule's axis once per placement, the origin's relation to it once per origin, then each direction.
// The result is bit-identical to ray_capsule's.
struct CapsuleAxis {
  Vector3 u = Vector3::Zero();  // unit axis a -> b (zero for a sphere)
  double length = 0.0;
};
CapsuleAxis capsule_axis(const Vector3& a, const Vector3& b) noexcept;

struct CapsuleOrigin {
  Vector3 oa;      // origin - a
  Vector3 ob;      // origin - b
  Vector3 o_perp;  // oa without its axial part
  double o_axial;  // oa along the axis
  double qc;       // |o_perp|^2 - radius^2
  bool inside;     // the origin is inside or on the capsule
};
CapsuleOrigin capsule_origin(const Vector3& origin, const Vector3& a, const Vector3& b,
                             const CapsuleAxis& axis, double radius) noexcept;
double ray_capsule(const CapsuleOrigin& origin, const CapsuleAxis& axis, double radius,
                   const Vector3& direction) noexcept;

// The intersection of the half-spaces n.x + offset <= 0 (n unit, outwards) given as (n_x, n_y, n_z,
// offset). No planes: nothing is hit.
double ray_halfspaces(const Ray& ray, std::span<const Eigen::Vector4d> planes) noexcept;

// The same with the origin's signed distances to the planes given (n.origin + offset, one per plane), for
// many rays from one origin. Bit-identical to ray_halfspaces.
double ray_halfspaces(const Vector3& direction, std::span<const Eigen::Vector4d> planes,
                      std::span<const double> origin_distance) noexcept;

}  // namespace cellguard::control
