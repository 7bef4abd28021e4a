#pragma once
// Ray casting against the convex solids of the scene. Each function returns the ray parameter t (metres
// along a unit direction) of the first point of the solid on the ray: 0 when the origin is inside or on
// the solid, kNoHit when the ray misses it. A ray that only grazes a solid (touches it in one point) hits.

#include "control/ray_cast.hpp"
#include "drivers/simcell/shapes.hpp"

namespace cellguard::simcell {

// The control layer's ray casting (the cell model casts the same rays), on the scene's own shapes.
using control::kNoHit;
using control::Ray;
using control::ray_sphere;

inline double ray_capsule(const Ray& ray, const CapsuleShape& capsule) noexcept {
  return control::ray_capsule(ray, capsule.a, capsule.b, capsule.radius);
}
double ray_box(const Ray& ray, const BoxShape& box) noexcept;
inline double ray_hull(const Ray& ray, const HullShape& hull) noexcept {
  return control::ray_halfspaces(ray, {hull.planes.data(), hull.plane_count});
}

}  // namespace cellguard::simcell
