#include "drivers/simcell/waypoint_path.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace cellguard::simcell {
namespace {

PathSpec l_shape() {
  PathSpec spec;
  spec.start_s = 2.0;
  spec.speed_mps = 1.5;
  spec.waypoints = {{Eigen::Vector2d(0, 0), 0.0, 0.5},   // leaves at 2.5
                    {Eigen::Vector2d(3, 0), 0.0, 1.0},   // 3 m at 1.5 m/s: arrives 4.5, leaves 5.5
                    {Eigen::Vector2d(3, 4), 2.0, 0.0}};  // 4 m at 2 m/s: arrives 7.5
  return spec;
}

TEST(WaypointPath, Timing) {
  const WaypointPath path(l_shape());
  EXPECT_DOUBLE_EQ(path.departure_s(0), 2.5);
  EXPECT_DOUBLE_EQ(path.arrival_s(1), 4.5);
  EXPECT_DOUBLE_EQ(path.departure_s(1), 5.5);
  EXPECT_DOUBLE_EQ(path.arrival_s(2), 7.5);
  EXPECT_DOUBLE_EQ(path.end_s(), 7.5);
}

TEST(WaypointPath, Positions) {
  const WaypointPath path(l_shape());
  EXPECT_TRUE(path.position(0.0).isApprox(Eigen::Vector2d(0, 0)));  // waiting for the start
  EXPECT_TRUE(path.position(2.4).isApprox(Eigen::Vector2d(0, 0)));  // first pause
  EXPECT_TRUE(path.position(3.5).isApprox(Eigen::Vector2d(1.5, 0)));
  EXPECT_TRUE(path.position(5.0).isApprox(Eigen::Vector2d(3, 0)));  // pausing at the corner
  EXPECT_TRUE(path.position(6.5).isApprox(Eigen::Vector2d(3, 2)));
  EXPECT_TRUE(path.position(100.0).isApprox(Eigen::Vector2d(3, 4)));  // stays at the end
}

TEST(WaypointPath, WalkingDirection) {
  const WaypointPath path(l_shape());
  EXPECT_TRUE(path.walking_direction(0.0).isApprox(Eigen::Vector2d(1, 0)));  // faces the first leg
  EXPECT_TRUE(path.walking_direction(3.0).isApprox(Eigen::Vector2d(1, 0)));
  EXPECT_TRUE(path.walking_direction(5.0).isApprox(Eigen::Vector2d(1, 0)));  // pausing: last leg
  EXPECT_TRUE(path.walking_direction(6.0).isApprox(Eigen::Vector2d(0, 1)));
  EXPECT_TRUE(path.walking_direction(50.0).isApprox(Eigen::Vector2d(0, 1)));
}

TEST(WaypointPath, SinglePointStandsStill) {
  PathSpec spec;
  spec.waypoints = {{Eigen::Vector2d(1, 2), 0.0, 0.0}};
  const WaypointPath path(spec);
  EXPECT_TRUE(path.position(10.0).isApprox(Eigen::Vector2d(1, 2)));
  EXPECT_TRUE(path.walking_direction(10.0).isZero());
}

TEST(WaypointPath, RefusesInvalidPaths) {
  PathSpec empty;
  EXPECT_THROW(WaypointPath{empty}, std::invalid_argument);
  PathSpec still = l_shape();
  still.speed_mps = 0.0;
  EXPECT_THROW(WaypointPath{still}, std::invalid_argument);
}

}  // namespace
}  // namespace cellguard::simcell
