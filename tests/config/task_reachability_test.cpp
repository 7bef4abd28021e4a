// The shipped scenarios' tasks must be executable by the IRB 140 with margin: every reference along a whole
// cycle has an inverse-kinematics solution (followed continuously, as the CLIK does) away from the joint
// limits, the wrist singularity q5 = 0 and the stretched or folded arm, and the arm's collision capsules and
// the tool stay clear of the known obstacles.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>

#include "control/kinematics.hpp"
#include "daemon/config/cell_config.hpp"
#include "daemon/config/task_config.hpp"
#include "tests/config/tcp_inverse_kinematics.hpp"
#include "tests/config/yaml_file_fixture.hpp"

namespace cellguard::config {
namespace {

using control::JointVector;
using control::Vector3;

const std::string kSourceDir = CELLGUARD_SOURCE_DIR;

constexpr double kJointMargin = 0.2;         // rad from either position limit
constexpr double kWristMargin = 0.5;         // rad: |q5| at least this
constexpr double kSingularValueMin = 0.05;   // of the TCP Jacobian (m/rad and rad/rad rows mixed)
constexpr double kObstacleClearance = 0.03;  // m between a capsule's surface and a known obstacle

// A lower bound of the distance from a point to a convex polytope (exact off the faces): the largest plane
// distance. Negative inside.
double clearance(const control::ConvexPolytope& polytope, const Vector3& point) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector4d& plane : polytope.planes) {
    worst = std::max(worst, plane.head<3>().dot(point) + plane[3]);
  }
  return worst;
}

struct Figures {
  double joint_margin = 1e9;
  double wrist = 1e9;
  double singular_value = 1e9;
  double obstacle_clearance = 1e9;
  int samples = 0;
};

// Checks one configuration and accumulates the worst figures.
void check_configuration(const control::CellModel& cell, const JointVector& q, double t, Figures& figures) {
  const control::RobotModel& robot = cell.robot;
  control::KinematicsData data;
  control::update_kinematics(robot, q, JointVector::Zero(), data);
  for (int j = 0; j < control::kNumJoints; ++j) {
    const auto& joint = robot.joints[static_cast<std::size_t>(j)];
    const double margin = std::min(q[j] - joint.lower, joint.upper - q[j]);
    figures.joint_margin = std::min(figures.joint_margin, margin);
    EXPECT_GE(margin, kJointMargin) << "t " << t << " joint " << j + 1 << " q " << q[j];
  }
  figures.wrist = std::min(figures.wrist, std::abs(q[4]));
  EXPECT_GE(std::abs(q[4]), kWristMargin) << "t " << t << " wrist singularity, q5 " << q[4];
  const Eigen::JacobiSVD<control::Jacobian> svd(control::frame_jacobian(data, control::kTcpFrame));
  figures.singular_value = std::min(figures.singular_value, svd.singularValues()(5));
  EXPECT_GE(svd.singularValues()(5), kSingularValueMin) << "t " << t << " near a singularity";

  // The arm's capsules and the tool (robot.tool_radius), sampled along their axes.
  struct Piece {
    Vector3 a, b;
    double radius;
    int frame;
  };
  std::vector<Piece> pieces;
  for (const control::Capsule& c : robot.capsules) {
    const control::Transform& f = data.frame[static_cast<std::size_t>(c.frame)];
    pieces.push_back({f * c.a, f * c.b, c.radius, c.frame});
  }
  const bool has_tool = std::any_of(robot.capsules.begin(), robot.capsules.end(),
                                    [](const control::Capsule& c) { return c.frame == control::kToolFrame; });
  EXPECT_TRUE(has_tool) << "the configuration has no tool capsule (robot.tool_radius)";
  for (const control::ConvexPolytope& obstacle : cell.obstacles) {
    const bool floor = obstacle.name == "floor";
    for (const Piece& piece : pieces) {
      if (floor && piece.frame < 2) continue;  // the base and the first link stand on the floor
      for (int k = 0; k <= 10; ++k) {
        const Vector3 p = piece.a + (k / 10.0) * (piece.b - piece.a);
        const double gap = clearance(obstacle, p) - piece.radius;
        figures.obstacle_clearance = std::min(figures.obstacle_clearance, gap);
        EXPECT_GE(gap, kObstacleClearance)
            << "t " << t << " frame " << piece.frame << " into " << obstacle.name;
      }
    }
  }
  ++figures.samples;
}

class TaskReachability : public ::testing::TestWithParam<const char*> {};

TEST_P(TaskReachability, WholeCycleIsReachableWithMargin) {
  const CellConfig config = load_cell_config(kSourceDir + "/config/cellguard.yaml");
  const control::TaskSpec spec =
      load_task_spec(kSourceDir + "/config/scenarios/" + std::string(GetParam()) + ".yaml");
  const control::TaskTrajectory trajectory(spec);

  // Seed: elbow up, wrist bent down, turned towards the first pose.
  const Vector3 first = spec.waypoints[0].pose.position;
  JointVector q;
  q << std::atan2(first.y(), first.x()), 0.3, -0.3, 0.0, 1.2, 0.0;
  Figures figures;
  const double dt = 0.02;
  const double end = std::max(trajectory.cycle_duration(), dt);
  for (double t = 0.0; t <= end + 1e-9; t += dt) {
    const testing::IkSolution solution =
        testing::solve_tcp_ik(config.cell.robot, trajectory.sample(t).pose, q);
    ASSERT_TRUE(solution.converged) << "no inverse kinematics at t " << t;
    // A continuous path: no jump to another branch between samples 20 ms apart.
    if (figures.samples > 0) {
      ASSERT_LT((solution.q - q).cwiseAbs().maxCoeff(), 0.1) << "t " << t;
    }
    q = solution.q;
    check_configuration(config.cell, q, t, figures);
  }
  std::cout << GetParam() << ": " << figures.samples << " samples over " << trajectory.cycle_duration()
            << " s; worst joint margin " << figures.joint_margin << " rad, min |q5| " << figures.wrist
            << " rad, min singular value " << figures.singular_value << ", min obstacle clearance "
            << figures.obstacle_clearance << " m\n";
}

INSTANTIATE_TEST_SUITE_P(Scenarios, TaskReachability,
                         ::testing::Values("fixed-pose", "linear-path", "pick-and-place"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           return testing::identifier(param_info.param);
                         });

}  // namespace
}  // namespace cellguard::config
