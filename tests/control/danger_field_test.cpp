#include "control/danger_field.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "field_reference.hpp"

namespace cellguard::control {
namespace {

using testing::reference_segment_field;

Vector3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector3 u(n(rng), n(rng), n(rng));
  return u.normalized();
}

double relative_error(double value, double reference) {
  return std::abs(value - reference) / std::max(std::abs(reference), 1e-300);
}

// Random segment of a link-like length with rigid-body-like or arbitrary endpoint velocities, and a point
// 5 mm to 3 m away from it, placed to hit the hard cases often: near the line, beyond the ends, alongside.
struct RandomCase {
  FieldSegment segment;
  Vector3 point;
};

RandomCase random_case(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RandomCase c;
  const double length = std::pow(10.0, -3.0 + 3.0 * unit(rng));  // 1 mm .. 1 m
  c.segment.p0 = Vector3(unit(rng), unit(rng), unit(rng)) - Vector3::Constant(0.5);
  const Vector3 axis = random_unit(rng);
  c.segment.p1 = c.segment.p0 + length * axis;
  c.segment.radius = 1e-3;
  const int velocity_kind = static_cast<int>(unit(rng) * 4);
  const Vector3 omega = random_unit(rng) * 3.0 * unit(rng);
  const Vector3 v0 = random_unit(rng) * 2.0 * unit(rng);
  switch (velocity_kind) {
    case 0:  // at rest
      break;
    case 1:  // rigid motion
      c.segment.v0 = v0;
      c.segment.v1 = v0 + omega.cross(c.segment.p1 - c.segment.p0);
      break;
    case 2:  // pure rotation about a point on the segment: |v| = 0 there (kink)
      c.segment.v0 = omega.cross(-unit(rng) * length * axis);
      c.segment.v1 = c.segment.v0 + omega.cross(c.segment.p1 - c.segment.p0);
      break;
    default:  // arbitrary (a configured model need not be rigid)
      c.segment.v0 = v0;
      c.segment.v1 = random_unit(rng) * 2.0 * unit(rng);
  }
  const double distance =
      std::pow(10.0, std::log10(0.005) + (std::log10(3.0) - std::log10(0.005)) * unit(rng));
  const double along = -0.5 + 2.0 * unit(rng);  // foot parameter, beyond both ends too
  const Vector3 foot = c.segment.p0 + along * length * axis;
  const Vector3 perp = axis.cross(random_unit(rng)).normalized();
  const int placement = static_cast<int>(unit(rng) * 3);
  if (placement == 0) {
    // On the line beyond an end.
    c.point = along < 0.5 ? Vector3(c.segment.p0 - distance * axis) : Vector3(c.segment.p1 + distance * axis);
  } else if (placement == 1) {
    // Near the line: tiny perpendicular offset.
    const Vector3 end =
        along < 0.5 ? Vector3(c.segment.p0 - distance * axis) : Vector3(c.segment.p1 + distance * axis);
    c.point = end + 1e-7 * distance * perp;
  } else {
    c.point = foot + distance * perp;
    // Keep the stated distance from the segment itself, not only from the line.
    const double t = std::clamp((c.point - c.segment.p0).dot(axis), 0.0, length);
    const Vector3 nearest = c.segment.p0 + t * axis;
    c.point = nearest + distance * (c.point - nearest).normalized();
  }
  return c;
}

int trials() {
  const char* e = std::getenv("CELLGUARD_FIELD_TRIALS");
  return e ? std::atoi(e) : 2000;
}
bool verbose() { return std::getenv("CELLGUARD_VERBOSE") != nullptr; }

TEST(DangerField, MatchesAdaptiveQuadratureOnRandomCases) {
  std::mt19937_64 rng(20261212);
  double worst_cdf = 0;
  double worst_gradient = 0;
  for (int trial = 0; trial < trials(); ++trial) {
    if (verbose()) std::printf("trial %d\n", trial);
    const RandomCase c = random_case(rng);
    const SegmentField f = segment_field(c.segment, c.point);
    const auto ref = reference_segment_field(c.segment, c.point);
    const double cdf = f.static_part + f.kinetic_part;
    const double cdf_ref = ref.static_part + ref.kinetic_part;
    const Vector3 grad = f.static_gradient + f.kinetic_gradient;
    const Vector3 grad_ref = ref.gradient_static + ref.gradient_kinetic;
    const double e_cdf = relative_error(cdf, cdf_ref);
    const double e_grad = (grad - grad_ref).norm() / grad_ref.norm();
    worst_cdf = std::max(worst_cdf, e_cdf);
    worst_gradient = std::max(worst_gradient, e_grad);
    ASSERT_LT(e_cdf, 1e-6) << "trial " << trial << " cdf " << cdf << " ref " << cdf_ref;
    ASSERT_LT(e_grad, 1e-6) << "trial " << trial << " grad " << grad.transpose() << " ref "
                            << grad_ref.transpose();
    ASSERT_LT(relative_error(f.static_part, ref.static_part), 1e-9) << "trial " << trial;
  }
  RecordProperty("worst_cdf_relative_error", std::to_string(worst_cdf));
  RecordProperty("worst_gradient_relative_error", std::to_string(worst_gradient));
  std::printf("worst relative error: cdf %.3g, gradient %.3g\n", worst_cdf, worst_gradient);
}

// The prepared segments (the controller's path, invariants once per cycle) and the plain ones give the same
// bits, and many segments at once (batches, a full interval queue) the same as one at a time.
TEST(DangerField, PreparedAndBatchedEvaluationMatchOneSegmentAtATime) {
  std::mt19937_64 rng(77);
  std::vector<FieldSegment> segments;
  std::vector<PreparedSegment> prepared;
  // 40 segments, rotating about a point on them (a kink in |v|: many quadrature intervals each), and a
  // zero-length one (a point element).
  for (int i = 0; i < 40; ++i) {
    RandomCase c = random_case(rng);
    const Vector3 omega = random_unit(rng) * 2.0;
    c.segment.v0 = omega.cross(c.segment.p0 - 0.5 * (c.segment.p0 + c.segment.p1));
    c.segment.v1 = omega.cross(c.segment.p1 - 0.5 * (c.segment.p0 + c.segment.p1));
    if (i == 17) c.segment.p1 = c.segment.p0;
    segments.push_back(c.segment);
    prepared.push_back(prepare_segment(c.segment));
  }
  for (int trial = 0; trial < 20; ++trial) {
    const Vector3 point = random_case(rng).point;
    const FieldSample plain = danger_field(segments, point);
    const FieldSample from_prepared = danger_field(prepared, point);
    EXPECT_EQ(plain.cdf, from_prepared.cdf);
    EXPECT_EQ(plain.gradient, from_prepared.gradient);
    double static_part = 0.0;
    double kinetic_part = 0.0;
    Vector3 gradient = Vector3::Zero();
    Vector3 kinetic_gradient = Vector3::Zero();
    for (const FieldSegment& s : segments) {
      const SegmentField f = segment_field(s, point);
      static_part += f.static_part;
      kinetic_part += f.kinetic_part;
      gradient += f.static_gradient;
      kinetic_gradient += f.kinetic_gradient;
    }
    EXPECT_EQ(plain.static_part, static_part);
    EXPECT_EQ(plain.kinetic_part, kinetic_part);
    EXPECT_EQ(plain.gradient, Vector3(gradient + kinetic_gradient));
  }
}

}  // namespace
}  // namespace cellguard::control
