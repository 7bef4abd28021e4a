#pragma once

#include <span>

#include "control/types.hpp"

// The kinetostatic danger field of the paper, eqs. (1)-(6), for a robot described by its wire model: a
// chain of straight segments whose endpoints move with known linear velocities (eq. 4).
namespace cellguard::control {

// One element of the wire model in the base frame. A zero-length segment is a point element.
struct FieldSegment {
  Vector3 p0 = Vector3::Zero();
  Vector3 p1 = Vector3::Zero();
  Vector3 v0 = Vector3::Zero();
  Vector3 v1 = Vector3::Zero();
  // Points closer than this to the segment are clamped onto the cylinder/capsule of this radius around
  // it, so that the field stays finite for points on or inside the link. Must be > 0.
  double radius = 0.01;
};

struct DangerFieldGains {
  double static_gain = 1.0;   // multiplies the SDF term (paper: 1)
  double kinetic_gain = 1.0;  // multiplies the KDF term (paper: 1)
};

struct FieldSample {
  double static_part = 0.0;            // sum of int dl / |p|
  double kinetic_part = 0.0;           // sum of int |v| (1 + cos) / |p|^2 dl
  double cdf = 0.0;                    // gains applied: static_gain*static + kinetic_gain*kinetic
  Vector3 gradient = Vector3::Zero();  // d cdf / d point
  Vector3 vector = Vector3::Zero();    // eq. (6): cdf * gradient / |gradient| (zero if gradient is zero)
};

// Contribution of one segment (gains not applied). The point is clamped per segment (see radius).
struct SegmentField {
  double static_part = 0.0;
  double kinetic_part = 0.0;
  Vector3 static_gradient = Vector3::Zero();
  Vector3 kinetic_gradient = Vector3::Zero();
};

// What the field of one segment needs that does not depend on the point: computed once per cycle and
// shared by every point evaluated in it (see prepare_segment).
struct PreparedSegment {
  Vector3 p0 = Vector3::Zero();      // start point (the centre for a point element)
  Vector3 v0 = Vector3::Zero();      // its velocity
  Vector3 s_hat = Vector3::UnitX();  // unit axis
  Vector3 g = Vector3::Zero();       // velocity gradient along the axis, (v1 - v0) / length
  double length = 0.0;
  double inv_length = 0.0;
  double radius = 0.01;
  // The speed along the line, |v(t)|^2 = g2 (t - t_kink)^2 + v_min2 with t measured from p0.
  double g2 = 0.0;
  double t_kink = 0.0;  // meaningful when g2 > 0
  double v_min2 = 0.0;
  double kink_width = 0.0;     // v_min / |g|: the distance over which the minimum of |v| is rounded
  bool point_element = false;  // shorter than the point element length: p0, v0 are the centre's
  bool at_rest = false;        // no speed anywhere: no speed integral
};

PreparedSegment prepare_segment(const FieldSegment& segment);

SegmentField segment_field(const PreparedSegment& segment, const Vector3& point);
SegmentField segment_field(const FieldSegment& segment, const Vector3& point);

// Cumulative danger field of the whole robot at one point, eq. (5), with its gradient and eq. (6).
// Allocation-free. The prepared form evaluates many points against the same segments without repeating
// their invariants; both give bit-identical results.
FieldSample danger_field(std::span<const PreparedSegment> segments, const Vector3& point,
                         const DangerFieldGains& gains = {});
FieldSample danger_field(std::span<const FieldSegment> segments, const Vector3& point,
                         const DangerFieldGains& gains = {});

}  // namespace cellguard::control
