#include "drivers/simcell/distance.hpp"

#include <algorithm>
#include <cmath>

namespace cellguard::simcell {
namespace {

// The unit vector from `from` to `to`, zero when they coincide.
Vector3 unit_towards(const Vector3& from, const Vector3& to, double distance) noexcept {
  return distance > 0.0 ? Vector3((to - from) / distance) : Vector3::Zero();
}

// The segment parameter in [0, 1] of the point nearest to the box, and that distance.
struct SegmentBoxMinimum {
  double s = 0.0;
  double distance = 0.0;
};

SegmentBoxMinimum segment_box_minimum(const Vector3& p0, const Vector3& p1, const BoxShape& box) noexcept {
  // The distance from a point to a convex set is convex, and so is its composition with the segment's
  // affine parametrisation: golden-section search finds the minimum over s in [0, 1].
  constexpr double kInvPhi = 0.6180339887498949;
  const auto at = [&](double s) { return point_box_distance(p0 + s * (p1 - p0), box); };
  double lo = 0.0;
  double hi = 1.0;
  double x1 = hi - kInvPhi * (hi - lo);
  double x2 = lo + kInvPhi * (hi - lo);
  double f1 = at(x1);
  double f2 = at(x2);
  for (int i = 0; i < 60 && f1 > 0.0 && f2 > 0.0; ++i) {  // 0.618^60 ~ 3e-13 of the segment
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = at(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = at(x2);
    }
  }
  // The smallest of the four, the earlier on a tie (the minimum's value as std::min of them).
  SegmentBoxMinimum best{x1, f1};
  const double f0 = at(0.0);
  const double f3 = at(1.0);
  if (f2 < best.distance) best = {x2, f2};
  if (f0 < best.distance) best = {0.0, f0};
  if (f3 < best.distance) best = {1.0, f3};
  return best;
}

}  // namespace

ClosestPoints segment_segment_closest(const Vector3& p0, const Vector3& p1, const Vector3& q0,
                                      const Vector3& q1) noexcept {
  constexpr double kTiny = 1e-18;
  const Vector3 d1 = p1 - p0;
  const Vector3 d2 = q1 - q0;
  const Vector3 r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  double s = 0.0;
  double t = 0.0;
  ClosestPoints out;
  if (a <= kTiny && e <= kTiny) {
    out.on_first = p0;
    out.on_second = q0;
  } else {
    if (a <= kTiny) {
      t = std::clamp(f / e, 0.0, 1.0);
    } else {
      const double c = d1.dot(r);
      if (e <= kTiny) {
        s = std::clamp(-c / a, 0.0, 1.0);
      } else {
        const double b = d1.dot(d2);
        const double denom = a * e - b * b;
        s = denom > kTiny ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;  // parallel: any s
        t = (b * s + f) / e;
        if (t < 0.0) {
          t = 0.0;
          s = std::clamp(-c / a, 0.0, 1.0);
        } else if (t > 1.0) {
          t = 1.0;
          s = std::clamp((b - c) / a, 0.0, 1.0);
        }
      }
    }
    out.on_first = p0 + s * d1;
    out.on_second = q0 + t * d2;
  }
  out.distance = (out.on_first - out.on_second).norm();
  out.direction = unit_towards(out.on_first, out.on_second, out.distance);
  return out;
}

double segment_segment_distance(const Vector3& p0, const Vector3& p1, const Vector3& q0,
                                const Vector3& q1) noexcept {
  return segment_segment_closest(p0, p1, q0, q1).distance;
}

double point_box_distance(const Vector3& point, const BoxShape& box) noexcept {
  const Vector3 local = box.pose.linear().transpose() * (point - box.pose.translation());
  const Vector3 outside = (local.cwiseAbs() - box.half_extents).cwiseMax(0.0);
  return outside.norm();
}

Vector3 point_box_closest(const Vector3& point, const BoxShape& box) noexcept {
  const Vector3 local = box.pose.linear().transpose() * (point - box.pose.translation());
  const Vector3 clamped = local.cwiseMax(-box.half_extents).cwiseMin(box.half_extents);
  return box.pose * clamped;
}

double segment_box_distance(const Vector3& p0, const Vector3& p1, const BoxShape& box) noexcept {
  return segment_box_minimum(p0, p1, box).distance;
}

ClosestPoints segment_box_closest(const Vector3& p0, const Vector3& p1, const BoxShape& box) noexcept {
  const SegmentBoxMinimum minimum = segment_box_minimum(p0, p1, box);
  ClosestPoints out;
  out.on_first = p0 + minimum.s * (p1 - p0);
  out.on_second = point_box_closest(out.on_first, box);
  out.distance = minimum.distance;
  out.direction = unit_towards(out.on_first, out.on_second, minimum.distance);
  return out;
}

double capsule_capsule_distance(const CapsuleShape& a, const CapsuleShape& b) noexcept {
  return std::max(0.0, segment_segment_distance(a.a, a.b, b.a, b.b) - a.radius - b.radius);
}

double capsule_box_distance(const CapsuleShape& capsule, const BoxShape& box) noexcept {
  return std::max(0.0, segment_box_distance(capsule.a, capsule.b, box) - capsule.radius);
}

ClosestPoints capsule_capsule_closest(const CapsuleShape& a, const CapsuleShape& b) noexcept {
  ClosestPoints out = segment_segment_closest(a.a, a.b, b.a, b.b);
  out.on_first += a.radius * out.direction;
  out.on_second -= b.radius * out.direction;
  out.distance = std::max(0.0, out.distance - a.radius - b.radius);
  return out;
}

ClosestPoints capsule_box_closest(const CapsuleShape& capsule, const BoxShape& box) noexcept {
  ClosestPoints out = segment_box_closest(capsule.a, capsule.b, box);
  out.on_first += capsule.radius * out.direction;
  out.distance = std::max(0.0, out.distance - capsule.radius);
  return out;
}

}  // namespace cellguard::simcell
