#include "control/ray_cast.hpp"

#include <algorithm>
#include <cmath>

namespace cellguard::control {
namespace {

// Below this a direction component counts as parallel to a face or an axis.
constexpr double kParallel = 1e-12;

// Entry of a ray whose origin is outside the sphere (c > 0).
double sphere_entry(const Vector3& to_origin, const Vector3& direction, double radius) noexcept {
  const double b = direction.dot(to_origin);
  const double c = to_origin.squaredNorm() - radius * radius;
  const double h = b * b - c;
  if (h < 0.0) {
    return kNoHit;
  }
  const double t = -b - std::sqrt(h);
  return t >= 0.0 ? t : kNoHit;  // t < 0: the sphere lies behind the origin
}

}  // namespace

double ray_sphere(const Ray& ray, const Vector3& centre, double radius) noexcept {
  const Vector3 to_origin = ray.origin - centre;
  if (to_origin.squaredNorm() <= radius * radius) {
    return 0.0;
  }
  return sphere_entry(to_origin, ray.direction, radius);
}

double ray_capsule(const Ray& ray, const Vector3& a, const Vector3& b, double radius) noexcept {
  const Vector3 axis = b - a;
  const double length = axis.norm();
  const double r2 = radius * radius;
  if (length == 0.0) {
    return ray_sphere(ray, a, radius);
  }
  const Vector3 u = axis / length;
  const Vector3 oa = ray.origin - a;
  const double o_axial = oa.dot(u);
  const Vector3 o_perp = oa - o_axial * u;
  // Inside: the origin's distance to the segment is within the radius.
  const double clamped = o_axial < 0.0 ? 0.0 : (o_axial > length ? length : o_axial);
  if ((oa - clamped * u).squaredNorm() <= r2) {
    return 0.0;
  }
  // The origin is outside. The capsule lies inside the infinite cylinder around its axis: a ray entering
  // that cylinder between the end planes enters the capsule there; otherwise it can only enter through the
  // end sphere on that side (the flat ends of the finite cylinder lie inside the spheres).
  const double d_axial = ray.direction.dot(u);
  const Vector3 d_perp = ray.direction - d_axial * u;
  const double qa = d_perp.squaredNorm();
  const double qc = o_perp.squaredNorm() - r2;
  if (qa <= kParallel) {
    // Along the axis: inside the cylinder it meets the nearer end sphere, outside it nothing.
    if (qc > 0.0) {
      return kNoHit;
    }
    return sphere_entry(d_axial > 0.0 ? oa : Vector3(ray.origin - b), ray.direction, radius);
  }
  const double qb = d_perp.dot(o_perp);
  const double h = qb * qb - qa * qc;
  if (h < 0.0) {
    return kNoHit;  // misses the infinite cylinder, so the capsule too
  }
  const double t_side = (-qb - std::sqrt(h)) / qa;
  const double s = o_axial + t_side * d_axial;
  if (t_side >= 0.0 && s >= 0.0 && s <= length) {
    return t_side;
  }
  // Entry point of the cylinder beyond an end, or behind the origin (the origin is inside the infinite
  // cylinder, beyond the end on its own side).
  const double end_axial = t_side >= 0.0 ? s : o_axial;
  return end_axial < 0.0 ? sphere_entry(oa, ray.direction, radius)
                         : sphere_entry(ray.origin - b, ray.direction, radius);
}

double ray_halfspaces(const Ray& ray, std::span<const Eigen::Vector4d> planes) noexcept {
  if (planes.empty()) return kNoHit;
  // Cyrus-Beck clipping of [0, inf) against every half-space.
  double t_enter = 0.0;
  double t_exit = kNoHit;
  for (const Eigen::Vector4d& plane : planes) {
    const double denom = plane.head<3>().dot(ray.direction);
    const double dist = plane.head<3>().dot(ray.origin) + plane[3];
    if (std::abs(denom) < kParallel) {
      if (dist > 0.0) {
        return kNoHit;  // parallel and outside this face
      }
      continue;
    }
    const double t = -dist / denom;
    if (denom < 0.0) {
      t_enter = std::max(t_enter, t);
    } else {
      t_exit = std::min(t_exit, t);
    }
    if (t_enter > t_exit) {
      return kNoHit;
    }
  }
  return t_enter;
}

}  // namespace cellguard::control
