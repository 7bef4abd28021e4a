#include "drivers/simcell/distance.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "drivers/simcell/random.hpp"

namespace cellguard::simcell {
namespace {

TEST(SegmentDistance, AnalyticCases) {
  // Skew, perpendicular: x axis and a line along y at height 2 over x = 0.5.
  EXPECT_NEAR(segment_segment_distance({0, 0, 0}, {1, 0, 0}, {0.5, -1, 2}, {0.5, 1, 2}), 2.0, 1e-12);
  // Parallel, overlapping.
  EXPECT_NEAR(segment_segment_distance({0, 0, 0}, {1, 0, 0}, {0.5, 0.3, 0}, {2, 0.3, 0}), 0.3, 1e-12);
  // Collinear, apart: end to end.
  EXPECT_NEAR(segment_segment_distance({0, 0, 0}, {1, 0, 0}, {1.5, 0, 0}, {3, 0, 0}), 0.5, 1e-12);
  // Crossing.
  EXPECT_NEAR(segment_segment_distance({-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}), 0.0, 1e-12);
  // Degenerate: points.
  EXPECT_NEAR(segment_segment_distance({0, 0, 0}, {0, 0, 0}, {3, 4, 0}, {3, 4, 0}), 5.0, 1e-12);
}

TEST(SegmentDistance, CapsulesSubtractTheirRadii) {
  const CapsuleShape a{{0, 0, 0}, {0, 0, 1}, 0.1};
  const CapsuleShape b{{1, 0, 0}, {1, 0, 1}, 0.2};
  EXPECT_NEAR(capsule_capsule_distance(a, b), 0.7, 1e-12);
  const CapsuleShape c{{0.25, 0, 0}, {0.25, 0, 1}, 0.2};
  EXPECT_EQ(capsule_capsule_distance(a, c), 0.0);  // overlapping
}

TEST(BoxDistance, PointAndSegment) {
  BoxShape box;
  box.pose.translation() = Vector3(1, 0, 0);
  box.half_extents = Vector3(0.5, 0.5, 0.5);
  EXPECT_NEAR(point_box_distance({3, 0, 0}, box), 1.5, 1e-12);
  EXPECT_NEAR(point_box_distance({2.5, 1.5, 0}, box), std::sqrt(2.0), 1e-12);
  EXPECT_EQ(point_box_distance({1.2, 0, 0}, box), 0.0);
  // A vertical segment beside the box, and one passing through it.
  EXPECT_NEAR(segment_box_distance({2, 0, -3}, {2, 0, 3}, box), 0.5, 1e-9);
  EXPECT_EQ(segment_box_distance({-3, 0, 0}, {3, 0.1, 0}, box), 0.0);
  // Brute force over the segment for a rotated box.
  box.pose.linear() = Eigen::AngleAxisd(0.6, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  SplitMix64 rng(3);
  for (int n = 0; n < 100; ++n) {
    const Vector3 p0(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    const Vector3 p1(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    double brute = 1e9;
    for (int k = 0; k <= 20000; ++k) {
      brute = std::min(brute, point_box_distance(p0 + (k / 20000.0) * (p1 - p0), box));
    }
    EXPECT_NEAR(segment_box_distance(p0, p1, box), brute, 1e-6) << n;
    EXPECT_LE(segment_box_distance(p0, p1, box), brute + 1e-12) << n;
  }
}

}  // namespace
}  // namespace cellguard::simcell
