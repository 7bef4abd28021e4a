#pragma once
// Ray casting against the convex solids of the scene. Each function returns the ray parameter t (metres
// along a unit direction) of the first point of the solid on the ray: 0 when the origin is inside or on
// the solid, kNoHit when the ray misses it. A ray that only grazes a solid (touches it in one point) hits.

#include <limits>

#include "drivers/simcell/shapes.hpp"

namespace cellguard::simcell {

inline constexpr double kNoHit = std::numeric_limits<double>::infinity();

struct Ray {
  Vector3 origin = Vector3::Zero();
  Vector3 direction = Vector3::UnitZ();  // unit
};

double ray_sphere(const Ray& ray, const Vector3& centre, double radius) noexcept;
double ray_capsule(const Ray& ray, const CapsuleShape& capsule) noexcept;
double ray_box(const Ray& ray, const BoxShape& box) noexcept;
double ray_hull(const Ray& ray, const HullShape& hull) noexcept;

}  // namespace cellguard::simcell
