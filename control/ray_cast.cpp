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

CapsuleAxis capsule_axis(const Vector3& a, const Vector3& b) noexcept {
  CapsuleAxis axis;
  const Vector3 along = b - a;
  axis.length = along.norm();
  if (axis.length != 0.0) axis.u = along / axis.length;
  return axis;
}

CapsuleOrigin capsule_origin(const Vector3& origin, const Vector3& a, const Vector3& b,
                             const CapsuleAxis& axis, double radius) noexcept {
  const double r2 = radius * radius;
  CapsuleOrigin o;
  o.oa = origin - a;
  o.ob = origin - b;
  if (axis.length == 0.0) {
    // A sphere.
    o.o_axial = 0.0;
    o.o_perp = o.oa;
    o.qc = o.oa.squaredNorm() - r2;
    o.inside = o.oa.squaredNorm() <= r2;
    return o;
  }
  o.o_axial = o.oa.dot(axis.u);
  o.o_perp = o.oa - o.o_axial * axis.u;
  // Inside: the origin's distance to the segment is within the radius.
  const double clamped = o.o_axial < 0.0 ? 0.0 : (o.o_axial > axis.length ? axis.length : o.o_axial);
  o.inside = (o.oa - clamped * axis.u).squaredNorm() <= r2;
  o.qc = o.o_perp.squaredNorm() - r2;
  return o;
}

double ray_capsule(const CapsuleOrigin& o, const CapsuleAxis& axis, double radius,
                   const Vector3& direction) noexcept {
  if (o.inside) {
    return 0.0;
  }
  if (axis.length == 0.0) {
    return sphere_entry(o.oa, direction, radius);
  }
  // The origin is outside. The capsule lies inside the infinite cylinder around its axis: a ray entering
  // that cylinder between the end planes enters the capsule there; otherwise it can only enter through the
  // end sphere on that side (the flat ends of the finite cylinder lie inside the spheres).
  const Vector3& u = axis.u;
  const double d_axial = direction.dot(u);
  const Vector3 d_perp = direction - d_axial * u;
  const double qa = d_perp.squaredNorm();
  if (qa <= kParallel) {
    // Along the axis: inside the cylinder it meets the nearer end sphere, outside it nothing.
    if (o.qc > 0.0) {
      return kNoHit;
    }
    return sphere_entry(d_axial > 0.0 ? o.oa : o.ob, direction, radius);
  }
  const double qb = d_perp.dot(o.o_perp);
  const double h = qb * qb - qa * o.qc;
  if (h < 0.0) {
    return kNoHit;  // misses the infinite cylinder, so the capsule too
  }
  const double t_side = (-qb - std::sqrt(h)) / qa;
  const double s = o.o_axial + t_side * d_axial;
  if (t_side >= 0.0 && s >= 0.0 && s <= axis.length) {
    return t_side;
  }
  // Entry point of the cylinder beyond an end, or behind the origin (the origin is inside the infinite
  // cylinder, beyond the end on its own side).
  const double end_axial = t_side >= 0.0 ? s : o.o_axial;
  return end_axial < 0.0 ? sphere_entry(o.oa, direction, radius) : sphere_entry(o.ob, direction, radius);
}

double ray_capsule(const Ray& ray, const Vector3& a, const Vector3& b, double radius) noexcept {
  const CapsuleAxis axis = capsule_axis(a, b);
  return ray_capsule(capsule_origin(ray.origin, a, b, axis, radius), axis, radius, ray.direction);
}

namespace {

// Cyrus-Beck clipping of [0, inf) against every half-space; origin_distance(i) = n_i.origin + offset_i.
template <class OriginDistance>
double clip_halfspaces(const Vector3& direction, std::span<const Eigen::Vector4d> planes,
                       OriginDistance&& origin_distance) noexcept {
  if (planes.empty()) return kNoHit;
  double t_enter = 0.0;
  double t_exit = kNoHit;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const Eigen::Vector4d& plane = planes[i];
    const double denom = plane.head<3>().dot(direction);
    const double dist = origin_distance(i);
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

}  // namespace

double ray_halfspaces(const Ray& ray, std::span<const Eigen::Vector4d> planes) noexcept {
  return clip_halfspaces(ray.direction, planes,
                         [&](std::size_t i) { return planes[i].head<3>().dot(ray.origin) + planes[i][3]; });
}

double ray_halfspaces(const Vector3& direction, std::span<const Eigen::Vector4d> planes,
                      std::span<const double> origin_distance) noexcept {
  return clip_halfspaces(direction, planes, [&](std::size_t i) { return origin_distance[i]; });
}

}  // namespace cellguard::control
