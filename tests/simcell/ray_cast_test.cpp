#include "drivers/simcell/ray_cast.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "control/point_filters.hpp"
#include "drivers/simcell/random.hpp"

namespace cellguard::simcell {
namespace {

Ray ray(Vector3 origin, Vector3 direction) { return {origin, direction.normalized()}; }

const CapsuleShape kUpright{Vector3(0, 0, 0), Vector3(0, 0, 1), 0.2};

TEST(RayCapsule, HitsTheSide) {
  EXPECT_NEAR(ray_capsule(ray({-2, 0, 0.5}, {1, 0, 0}), kUpright), 1.8, 1e-12);
}

TEST(RayCapsule, HitsAnEndCap) {
  // At height 1.1 the ray meets the upper hemisphere at x = -sqrt(0.2^2 - 0.1^2).
  EXPECT_NEAR(ray_capsule(ray({-2, 0, 1.1}, {1, 0, 0}), kUpright), 2.0 - std::sqrt(0.03), 1e-12);
  EXPECT_NEAR(ray_capsule(ray({0, 0, 3}, {0, 0, -1}), kUpright), 1.8, 1e-12);
  EXPECT_NEAR(ray_capsule(ray({0, 0, -3}, {0, 0, 1}), kUpright), 2.8, 1e-12);
}

TEST(RayCapsule, Misses) {
  EXPECT_EQ(ray_capsule(ray({-2, 0.3, 0.5}, {1, 0, 0}), kUpright), kNoHit);
  EXPECT_EQ(ray_capsule(ray({-2, 0, 0.5}, {-1, 0, 0}), kUpright), kNoHit);  // capsule behind the origin
  EXPECT_EQ(ray_capsule(ray({-2, 0, 1.3}, {1, 0, 0}), kUpright), kNoHit);   // above the cap
}

TEST(RayCapsule, InsideIsZero) {
  EXPECT_EQ(ray_capsule(ray({0.1, 0, 0.5}, {1, 0, 0}), kUpright), 0.0);
  EXPECT_EQ(ray_capsule(ray({0, 0, 1.15}, {0, 0, 1}), kUpright), 0.0);  // inside the cap
}

TEST(RayCapsule, GrazingTouches) {
  EXPECT_NEAR(ray_capsule(ray({-2, 0.2 - 1e-9, 0.5}, {1, 0, 0}), kUpright), 2.0, 1e-3);
  EXPECT_EQ(ray_capsule(ray({-2, 0.2 + 1e-6, 0.5}, {1, 0, 0}), kUpright), kNoHit);
}

TEST(RayCapsule, ObliqueRaysAgreeWithMarching) {
  // Brute force: march in 0.1 mm steps until a point lies within the radius of the segment.
  const CapsuleShape tilted{Vector3(0.3, -0.2, 0.1), Vector3(0.9, 0.4, 0.7), 0.15};
  SplitMix64 rng(5);
  int hits = 0;
  for (int n = 0; n < 200; ++n) {
    const Vector3 origin(rng.uniform(-1.5, -0.5), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vector3 target(rng.uniform(0.2, 1.0), rng.uniform(-0.4, 0.6), rng.uniform(-0.1, 0.9));
    const Ray r = ray(origin, target - origin);
    double marched = kNoHit;
    for (double t = 0.0; t < 4.0; t += 1e-4) {
      if (control::distance_to_segment(r.origin + t * r.direction, tilted.a, tilted.b) <= tilted.radius) {
        marched = t;
        break;
      }
    }
    const double exact = ray_capsule(r, tilted);
    if (marched == kNoHit) {
      EXPECT_EQ(exact, kNoHit) << n;
    } else {
      ++hits;
      EXPECT_NEAR(exact, marched, 1.1e-4) << n;
    }
  }
  EXPECT_GT(hits, 50);  // the sample exercises hits as well as misses
}

TEST(RaySphere, AnalyticCases) {
  const Vector3 c(1, 2, 3);
  EXPECT_NEAR(ray_sphere(ray({1, 2, 0}, {0, 0, 1}), c, 0.5), 2.5, 1e-12);
  EXPECT_EQ(ray_sphere(ray({1, 2.6, 0}, {0, 0, 1}), c, 0.5), kNoHit);
  EXPECT_EQ(ray_sphere(ray({1, 2, 0}, {0, 0, -1}), c, 0.5), kNoHit);
  EXPECT_EQ(ray_sphere(ray({1, 2, 3.2}, {0, 0, 1}), c, 0.5), 0.0);
  // A zero-length capsule is the same sphere.
  EXPECT_NEAR(ray_capsule(ray({1, 2, 0}, {0, 0, 1}), {c, c, 0.5}), 2.5, 1e-12);
  EXPECT_NEAR(ray_sphere(ray({1, 2.5 - 1e-9, 0}, {0, 0, 1}), c, 0.5), 3.0, 1e-3);  // grazing
}

BoxShape box(Vector3 centre, Vector3 half, double yaw = 0.0) {
  BoxShape b;
  b.pose = Transform::Identity();
  b.pose.linear() = Eigen::AngleAxisd(yaw, Vector3::UnitZ()).toRotationMatrix();
  b.pose.translation() = centre;
  b.half_extents = half;
  return b;
}

TEST(RayBox, AxisAligned) {
  const BoxShape b = box({3, 0, 0}, {1, 1, 1});
  EXPECT_NEAR(ray_box(ray({0, 0, 0}, {1, 0, 0}), b), 2.0, 1e-12);
  EXPECT_NEAR(ray_box(ray({3, 0, 5}, {0, 0, -1}), b), 4.0, 1e-12);
  EXPECT_EQ(ray_box(ray({0, 2, 0}, {1, 0, 0}), b), kNoHit);        // parallel, beside
  EXPECT_EQ(ray_box(ray({0, 0, 0}, {-1, 0, 0}), b), kNoHit);       // behind
  EXPECT_EQ(ray_box(ray({3.5, 0.2, 0}, {0, 1, 0}), b), 0.0);       // inside
  EXPECT_NEAR(ray_box(ray({0, 1, 0}, {1, 0, 0}), b), 2.0, 1e-12);  // grazing along a face
}

TEST(RayBox, Rotated) {
  // Rotated 45 degrees about z: along y = 0 the box spans |x - 2| <= 0.2 sqrt(2).
  const BoxShape b = box({2, 0, 0}, {0.5, 0.2, 0.3}, std::numbers::pi / 4);
  EXPECT_NEAR(ray_box(ray({0, 0, 0}, {1, 0, 0}), b), 2.0 - 0.2 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(ray_box(ray({0, 0, 0.31}, {1, 0, 0}), b), kNoHit);
}

TEST(RayHull, Tetrahedron) {
  const std::array<Vector3, 4> v{Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0), Vector3(0, 0, 1)};
  const HullShape hull = hull_from_vertices(v);
  EXPECT_EQ(hull.plane_count, 4u);
  EXPECT_NEAR(ray_hull(ray({0.2, 0.2, 5}, {0, 0, -1}), hull), 4.4, 1e-12);  // slanted face x+y+z=1
  EXPECT_NEAR(ray_hull(ray({0.2, 0.2, -5}, {0, 0, 1}), hull), 5.0, 1e-12);
  EXPECT_EQ(ray_hull(ray({1, 1, 5}, {0, 0, -1}), hull), kNoHit);
  EXPECT_EQ(ray_hull(ray({0.1, 0.1, 0.1}, {1, 0, 0}), hull), 0.0);
}

TEST(RayHull, CubeWithInteriorPointHasSixFaces) {
  std::array<Vector3, 9> v;
  for (int i = 0; i < 8; ++i) {
    v[static_cast<std::size_t>(i)] = Vector3(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  }
  v[8] = Vector3(0.5, 0.5, 0.5);
  const HullShape hull = hull_from_vertices(v);
  EXPECT_EQ(hull.plane_count, 6u);
  EXPECT_NEAR(ray_hull(ray({-1, 0.5, 0.5}, {1, 0, 0}), hull), 1.0, 1e-12);
}

TEST(RayHull, RefusesFlatVertexSets) {
  const std::array<Vector3, 4> flat{Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0), Vector3(1, 1, 0)};
  EXPECT_THROW(hull_from_vertices(flat), std::invalid_argument);
  const std::array<Vector3, 3> few{Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0)};
  EXPECT_THROW(hull_from_vertices(few), std::invalid_argument);
}

TEST(RayHull, AgreesWithTheBoxItWasMadeFrom) {
  const BoxShape b = box({0.5, -0.3, 0.4}, {0.3, 0.2, 0.1}, 0.7);
  const HullShape hull = hull_from_box(b);
  SplitMix64 rng(11);
  for (int n = 0; n < 500; ++n) {
    const Vector3 origin(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
    const Vector3 target =
        b.pose * Vector3(rng.uniform(-0.5, 0.5), rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2));
    const Ray r = ray(origin, target - origin);
    const double from_box = ray_box(r, b);
    const double from_hull = ray_hull(r, hull);
    if (from_box == kNoHit) {
      EXPECT_EQ(from_hull, kNoHit) << n;
    } else {
      EXPECT_NEAR(from_hull, from_box, 1e-9) << n;
    }
  }
}

}  // namespace
}  // namespace cellguard::simcell
