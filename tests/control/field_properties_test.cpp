// Properties of the danger field that hold for any robot state (randomised), beside the accuracy test.
#include <gtest/gtest.h>

#include <random>

#include "control/danger_field.hpp"
#include "control/kinematics.hpp"
#include "control/wire_model.hpp"
#include "test_model.hpp"

namespace cellguard::control {
namespace {

FieldSegment segment(Vector3 p0, Vector3 p1, Vector3 v0 = Vector3::Zero(), Vector3 v1 = Vector3::Zero()) {
  FieldSegment s;
  s.p0 = p0;
  s.p1 = p1;
  s.v0 = v0;
  s.v1 = v1;
  s.radius = 0.01;
  return s;
}

double cdf(const FieldSegment& s, const Vector3& p) {
  const FieldSegment one[] = {s};
  return danger_field(one, p).cdf;
}

TEST(FieldProperties, StaticFieldOfASegmentHasTheClosedForm) {
  // Point on the perpendicular bisector at distance h of a segment of length L:
  // int_0^1 dl / |p| = (2/L) asinh(L / (2h)).
  const FieldSegment s = segment({-0.2, 0, 0}, {0.2, 0, 0});
  for (double h : {0.01, 0.1, 1.0}) {
    EXPECT_NEAR(segment_field(s, {0, h, 0}).static_part, 2.0 / 0.4 * std::asinh(0.4 / (2 * h)), 1e-12);
  }
  // On the line beyond the end: int_0^1 dl / (d + L l) = ln((d + L)/d) / L.
  EXPECT_NEAR(segment_field(s, {0.5, 0, 0}).static_part, std::log(0.7 / 0.3) / 0.4, 1e-12);
}

TEST(FieldProperties, PositiveAndDecreasingWithDistance) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const FieldSegment s = segment({u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)},
                                   {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)});
    const Vector3 direction = Vector3(u(rng), u(rng), u(rng)).normalized();
    const Vector3 mid = 0.5 * (s.p0 + s.p1);
    // Far from a finite segment, the field falls monotonically along any ray from it.
    double previous = cdf(s, mid + 3.0 * direction);
    EXPECT_GT(previous, 0.0);
    for (double d = 4.0; d < 30.0; d += 1.0) {
      const double value = cdf(s, mid + d * direction);
      EXPECT_GT(value, 0.0);
      EXPECT_LT(value, previous);
      previous = value;
    }
    // The static part decreases along the outward normal of the segment everywhere.
    const Vector3 axis = (s.p1 - s.p0).normalized();
    const Vector3 normal = axis.cross(direction).normalized();
    double previous_static = segment_field(s, mid + 0.02 * normal).static_part;
    for (double d = 0.05; d < 3.0; d *= 1.5) {
      const double value = segment_field(s, mid + d * normal).static_part;
      EXPECT_LT(value, previous_static);
      previous_static = value;
    }
  }
}

TEST(FieldProperties, ZeroVelocityGivesTheStaticField) {
  const FieldSegment s = segment({0, 0, 0}, {0.3, 0.1, 0});
  const SegmentField f = segment_field(s, {0.1, 0.4, 0.2});
  EXPECT_EQ(f.kinetic_part, 0.0);
  EXPECT_TRUE(f.kinetic_gradient.isZero());
  EXPECT_GT(f.static_part, 0.0);
}

TEST(FieldProperties, ApproachIsMoreDangerousThanRetreatAtEqualSpeed) {
  const Vector3 velocity(0, 0.5, 0);
  const FieldSegment approaching = segment({0, 0, 0}, {0.3, 0, 0}, velocity, velocity);
  const FieldSegment retreating = segment({0, 0, 0}, {0.3, 0, 0}, -velocity, -velocity);
  const Vector3 point(0.15, 0.4, 0);
  const SegmentField a = segment_field(approaching, point);
  const SegmentField r = segment_field(retreating, point);
  EXPECT_GT(a.kinetic_part, r.kinetic_part);
  EXPECT_EQ(a.static_part, r.static_part);
  // Moving straight away: 1 + cos = 0 everywhere on the segment's plane of symmetry? Not exactly; but the
  // kinetic part of a retreat is still non-negative.
  EXPECT_GE(r.kinetic_part, 0.0);
}

TEST(FieldProperties, SymmetricUnderMirrorAndRigidMotion) {
  const FieldSegment s = segment({-0.2, 0, 0}, {0.2, 0, 0}, {0, 0.3, 0.1}, {0, 0.3, 0.1});
  // Mirror x -> -x maps the segment (and its uniform velocity) onto itself.
  EXPECT_NEAR(cdf(s, {0.13, 0.3, -0.2}), cdf(s, {-0.13, 0.3, -0.2}), 1e-12);
  // A rigid motion of the whole scene leaves the field unchanged.
  const Transform t =
      Eigen::Translation3d(0.3, -0.7, 1.1) * Eigen::AngleAxisd(0.8, Vector3(1, 2, 3).normalized());
  FieldSegment moved = s;
  moved.p0 = t * s.p0;
  moved.p1 = t * s.p1;
  moved.v0 = t.linear() * s.v0;
  moved.v1 = t.linear() * s.v1;
  const Vector3 p(0.05, 0.25, 0.1);
  EXPECT_NEAR(cdf(s, p), cdf(moved, t * p), 1e-11);
  const FieldSegment one[] = {s};
  const FieldSegment other[] = {moved};
  EXPECT_LT((t.linear() * danger_field(one, p).gradient - danger_field(other, t * p).gradient).norm(), 1e-9);
}

TEST(FieldProperties, GradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const FieldSegment s = segment({u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)},
                                   {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)});
    const Vector3 p = 0.5 * (s.p0 + s.p1) + 0.5 * Vector3(u(rng), u(rng), u(rng)) + Vector3(0, 0, 0.3);
    const FieldSegment one[] = {s};
    const FieldSample f = danger_field(one, p);
    constexpr double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Vector3 dp = Vector3::Zero();
      dp[k] = h;
      const double numeric = (cdf(s, p + dp) - cdf(s, p - dp)) / (2 * h);
      EXPECT_NEAR(f.gradient[k], numeric, 1e-5 * std::max(1.0, f.gradient.norm())) << "trial " << trial;
    }
    EXPECT_NEAR(f.vector.norm(), f.cdf, 1e-12 * f.cdf);
    EXPECT_GT(f.vector.dot(f.gradient), 0.0);
  }
}

TEST(FieldProperties, GainsScaleTheParts) {
  const FieldSegment s[] = {segment({0, 0, 0}, {0.3, 0, 0}, {0, 1, 0}, {0, 0.5, 0})};
  const Vector3 p(0.1, 0.3, 0.1);
  const FieldSample unit = danger_field(s, p);
  const FieldSample scaled = danger_field(s, p, {2.0, 0.5});
  EXPECT_NEAR(scaled.cdf, 2.0 * unit.static_part + 0.5 * unit.kinetic_part, 1e-12);
  EXPECT_EQ(scaled.static_part, unit.static_part);
}

TEST(FieldProperties, PointsInsideTheCapsuleAreClampedToItsSurface) {
  FieldSegment s = segment({0, 0, 0}, {0.4, 0, 0}, {0, 0.2, 0}, {0, 0.6, 0});
  s.radius = 0.05;
  const SegmentField surface = segment_field(s, {0.2, 0.05, 0});
  for (double y : {0.04, 0.01, 1e-9}) {
    const SegmentField inside = segment_field(s, {0.2, y, 0});
    EXPECT_NEAR(inside.static_part, surface.static_part, 1e-9);
    EXPECT_NEAR(inside.kinetic_part, surface.kinetic_part, 1e-9);
  }
  // Exactly on the axis and beyond an end cap: finite.
  for (const Vector3& p : {Vector3(0.2, 0, 0), Vector3(0.42, 0, 0), Vector3(0.0, 0, 0)}) {
    const SegmentField f = segment_field(s, p);
    EXPECT_TRUE(std::isfinite(f.static_part) && std::isfinite(f.kinetic_part)) << p.transpose();
    EXPECT_TRUE(f.static_gradient.allFinite() && f.kinetic_gradient.allFinite()) << p.transpose();
    EXPECT_LE(f.static_part, 1.0 / 0.05 * 1.0000001);
  }
}

TEST(FieldProperties, ZeroLengthSegmentIsAPointElement) {
  const Vector3 c(0.1, 0.2, 0.3);
  const Vector3 v(0.3, -0.2, 0.1);
  const FieldSegment point = segment(c, c, v, v);
  const Vector3 p(0.5, 0.1, 0.2);
  const SegmentField f = segment_field(point, p);
  const Vector3 w = p - c;
  const double d = w.norm();
  EXPECT_NEAR(f.static_part, 1.0 / d, 1e-12);
  EXPECT_NEAR(f.kinetic_part, v.norm() * (1 + v.dot(w) / (v.norm() * d)) / (d * d), 1e-12);
  // A very short segment tends to the point element.
  const FieldSegment tiny = segment(c - Vector3(1e-6, 0, 0), c + Vector3(1e-6, 0, 0), v, v);
  const SegmentField t = segment_field(tiny, p);
  EXPECT_NEAR(t.static_part, f.static_part, 1e-9);
  EXPECT_NEAR(t.kinetic_part, f.kinetic_part, 1e-9);
}

TEST(WireModel, DefaultModelLeavesOutTheCoincidentWrist) {
  const RobotModel& model = testing::irb140();
  const WireModel wire = make_wire_model(model, {});
  ASSERT_EQ(wire.segments.size(), 6u);  // base-1, 1-2, 2-3, 3-4, 4-6 (5 dropped), 6-tcp
  EXPECT_EQ(wire.segments[4].from, 4);
  EXPECT_EQ(wire.segments[4].to, 6);
  EXPECT_DOUBLE_EQ(wire.segments[2].radius, 0.075);  // link_2's capsule

  WireModelOptions keep;
  keep.skip_coincident = false;
  const WireModel full = make_wire_model(model, keep);
  ASSERT_EQ(full.segments.size(), 7u);
  KinematicsData data;
  JointVector q;
  q << 0.3, 0.2, -0.4, 0.5, 0.6, 0.1;
  JointVector qd;
  qd << 0.5, -0.3, 0.4, 1.0, -1.0, 2.0;
  update_kinematics(model, q, qd, data);
  WireSegments segments;
  update_wire_segments(full, data, segments);
  EXPECT_EQ((segments.segment[4].p1 - segments.segment[4].p0).norm(), 0.0);  // link_4 -> link_5
  const FieldSample f = danger_field(segments.view(), Vector3(0.6, 0.2, 0.5));
  EXPECT_TRUE(std::isfinite(f.cdf));
  EXPECT_GT(f.cdf, 0.0);

  WireModelOptions bad;
  bad.frames = {kBaseFrame};
  EXPECT_THROW(make_wire_model(model, bad), ModelError);
}

TEST(WireModel, SegmentsFollowTheKinematics) {
  const RobotModel& model = testing::irb140();
  const WireModel wire = make_wire_model(model, {});
  KinematicsData data;
  JointVector q;
  q << -0.3, 0.4, -0.2, 0.1, 0.9, -0.5;
  JointVector qd;
  qd << 0.2, 0.3, -0.4, 0.5, -0.6, 0.7;
  update_kinematics(model, q, qd, data);
  WireSegments segments;
  update_wire_segments(wire, data, segments);
  ASSERT_EQ(segments.count, 6);
  for (int i = 0; i < segments.count; ++i) {
    const WireSegment& w = wire.segments[i];
    EXPECT_TRUE(segments.segment[i].p0.isApprox(data.frame[w.from].translation()));
    EXPECT_TRUE(segments.segment[i].v1.isApprox(frame_jacobian(data, w.to).topRows<3>() * qd, 1e-12) ||
                segments.segment[i].v1.isZero());
  }
  // Consecutive segments share endpoints.
  for (int i = 1; i < segments.count; ++i) EXPECT_EQ(segments.segment[i].p0, segments.segment[i - 1].p1);
}

}  // namespace
}  // namespace cellguard::control
