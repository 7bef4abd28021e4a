// The task-release thresholds of config/thresholds/derived.yaml come from reference situations evaluated with
// the project's own danger field (docs/controller.md, "Task-release thresholds"): a point at a given distance
// from the forearm's axis, the robot at rest in the task poses of the shipped scenarios, several directions
// around the forearm. This test recomputes the CDF of those situations, prints the table of the document,
// and fails when the field, the wire model or the configured thresholds no longer match the derivation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/danger_field.hpp"
#include "control/kinematics.hpp"
#include "control/point_filters.hpp"
#include "control/task_release.hpp"
#include "control/wire_model.hpp"
#include "daemon/config/cell_config.hpp"
#include "daemon/config/controller_config.hpp"
#include "daemon/config/task_config.hpp"
#include "tests/config/tcp_inverse_kinematics.hpp"
#include "tests/config/yaml_file_fixture.hpp"

namespace cellguard::control {
namespace {

const std::string kSourceDir = CELLGUARD_SOURCE_DIR;
const std::string kCellConfig = kSourceDir + "/config/cellguard.yaml";

// Reference situations: axis distance (m) of the point from the forearm at rest.
constexpr double kFBegins = 0.62;      // f starts to fall: delta_th_f (1 - epsilon_f)
constexpr double kFZero = 0.48;        // f = 0: delta_th_f (1 + epsilon_f)
constexpr double kMBegins = 0.40;      // m starts to fall: delta_th (1 - epsilon)
constexpr double kMZero = 0.30;        // m = 0: delta_th (1 + epsilon)
constexpr double kSensorRange = 0.80;  // the Sharp sensors' largest distance: must stay "low"
constexpr int kDirections = 16;        // around the forearm, every 22.5 degrees
// The boundaries of the configured thresholds fall within this of the reference distances (the numbers
// in derived.yaml are rounded).
constexpr double kDistanceTolerance = 0.01;

struct PoseCase {
  std::string name;
  KinematicsData data;
  WireSegments segments;  // at rest
};

struct Stats {
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
  int count = 0;
};

class ThresholdDerivation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cell_ = new config::CellConfig(config::load_cell_config(kCellConfig));
    params_ = new ControllerParams(config::load_controller_params(kCellConfig));
    poses_ = new std::vector<PoseCase>(task_poses());
  }
  static void TearDownTestSuite() {
    delete poses_;
    delete params_;
    delete cell_;
  }

  // The distinct waypoints of the shipped scenarios' tasks, solved for the joints (elbow up, wrist down).
  static std::vector<PoseCase> task_poses() {
    std::vector<PoseCase> poses;
    std::vector<TaskPose> seen;
    for (const char* scenario : {"pick-and-place", "linear-path", "fixed-pose"}) {
      const TaskSpec spec = config::load_task_spec(kSourceDir + "/config/scenarios/" + scenario + ".yaml");
      for (int i = 0; i < spec.count; ++i) {
        const TaskPose& pose = spec.waypoints[static_cast<std::size_t>(i)].pose;
        const bool duplicate = std::any_of(seen.begin(), seen.end(), [&](const TaskPose& other) {
          return (other.position - pose.position).norm() < 1e-9 &&
                 other.orientation.angularDistance(pose.orientation) < 1e-9;
        });
        if (duplicate) continue;
        seen.push_back(pose);
        JointVector seed;
        seed << std::atan2(pose.position.y(), pose.position.x()), 0.3, -0.3, 0.0, 1.2, 0.0;
        const config::testing::IkSolution ik = config::testing::solve_tcp_ik(cell_->cell.robot, pose, seed);
        if (!ik.converged) throw std::runtime_error(std::string("no IK for a waypoint of ") + scenario);
        PoseCase c;
        c.name = std::string(scenario) + "[" + std::to_string(i) + "]";
        update_kinematics(cell_->cell.robot, ik.q, JointVector::Zero(), c.data);
        update_wire_segments(cell_->cell.wire, c.data, c.segments);
        poses.push_back(std::move(c));
      }
    }
    return poses;
  }

  static int forearm_segment() {
    const RobotModel& robot = cell_->cell.robot;
    const int from = robot.frame_index("link_3");
    const int to = robot.frame_index("link_4");
    for (std::size_t i = 0; i < cell_->cell.wire.segments.size(); ++i) {
      if (cell_->cell.wire.segments[i].from == from && cell_->cell.wire.segments[i].to == to) {
        return static_cast<int>(i);
      }
    }
    return -1;
  }

  // A point the situation may use: the forearm is its nearest segment (so `distance` is the axis distance
  // the situation names), and the detection would count it (not on the robot, not in a known obstacle).
  static bool usable(const PoseCase& pose, int forearm, const Vector3& point, double distance) {
    for (int i = 0; i < pose.segments.count; ++i) {
      const FieldSegment& s = pose.segments.segment[static_cast<std::size_t>(i)];
      if (i != forearm && distance_to_segment(point, s.p0, s.p1) < distance - 1e-9) return false;
    }
    const DetectionParams& detection = cell_->cell.detection;
    if (on_robot(cell_->cell.robot, pose.data, point, detection.self_margin)) return false;
    for (const ConvexPolytope& obstacle : cell_->cell.obstacles) {
      if (contains(obstacle, point, detection.obstacle_tolerance)) return false;
    }
    return true;
  }

  // CDF of every usable point at `distance` from the forearm's midpoint, perpendicular to it, over all
  // poses and directions. With `speed` > 0 the forearm and the links after it (wrist, tool) translate at
  // that speed towards the point (the kinetic part at its largest, cos = 1); the base, link 1 and the
  // upper arm stay at rest.
  static std::vector<double> samples(double distance, double speed) {
    const int forearm = forearm_segment();
    std::vector<double> cdf;
    for (const PoseCase& pose : *poses_) {
      const FieldSegment& f = pose.segments.segment[static_cast<std::size_t>(forearm)];
      const Vector3 axis = (f.p1 - f.p0).normalized();
      const Vector3 middle = 0.5 * (f.p0 + f.p1);
      // Direction 0 points up (the vertical's part normal to the forearm), then round the axis.
      Vector3 up = Vector3::UnitZ() - Vector3::UnitZ().dot(axis) * axis;
      up = up.norm() > 1e-6 ? up.normalized() : axis.unitOrthogonal();
      const Vector3 side = axis.cross(up);
      for (int k = 0; k < kDirections; ++k) {
        const double angle = 2.0 * std::numbers::pi * k / kDirections;
        const Vector3 direction = std::cos(angle) * up + std::sin(angle) * side;
        const Vector3 point = middle + distance * direction;
        if (!usable(pose, forearm, point, distance)) continue;
        WireSegments moving = pose.segments;
        for (int i = forearm; i < moving.count; ++i) {
          moving.segment[static_cast<std::size_t>(i)].v0 = speed * direction;
          moving.segment[static_cast<std::size_t>(i)].v1 = speed * direction;
        }
        cdf.push_back(danger_field(moving.view(), point, cell_->cell.detection.gains).cdf);
      }
    }
    return cdf;
  }

  static Stats stats(std::vector<double> values) {
    Stats s;
    s.count = static_cast<int>(values.size());
    if (values.empty()) return s;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    s.median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    s.min = values.front();
    s.max = values.back();
    return s;
  }

  // The largest axis distance (1 mm grid) at which the median CDF reaches `cdf`: the boundary of that
  // threshold. Scanned from far to near (10 mm, then 1 mm), since the set of usable points changes with
  // the distance.
  static double boundary_distance(double cdf, double speed) {
    const auto reached = [&](int millimetres) {
      return stats(samples(1e-3 * millimetres, speed)).median >= cdf;
    };
    for (int coarse = 2000; coarse >= 150; coarse -= 10) {
      if (!reached(coarse)) continue;
      for (int fine = std::min(coarse + 9, 2000); fine > coarse; --fine) {
        if (reached(fine)) return 1e-3 * fine;
      }
      return 1e-3 * coarse;
    }
    return 0.0;
  }

  static double m_of(double cdf) { return release_factor(cdf, params_->delta_th, params_->epsilon); }
  static double f_of(double cdf) { return release_factor(cdf, params_->delta_th_f, params_->epsilon_f); }
  static DangerLevel level_of(double cdf) { return classify_danger(m_of(cdf), f_of(cdf), false); }

  static config::CellConfig* cell_;
  static ControllerParams* params_;
  static std::vector<PoseCase>* poses_;
};

config::CellConfig* ThresholdDerivation::cell_ = nullptr;
ControllerParams* ThresholdDerivation::params_ = nullptr;
std::vector<PoseCase>* ThresholdDerivation::poses_ = nullptr;

TEST_F(ThresholdDerivation, SetUpHasTheForearmAndTheTaskPoses) {
  ASSERT_GE(forearm_segment(), 0) << "no link_3 -> link_4 segment in the wire model";
  EXPECT_EQ(poses_->size(), 9u);  // 6 of pick-and-place, 2 of linear-path, 1 of fixed-pose
  for (const double d : {kMZero, kMBegins, kFZero, kFBegins, kSensorRange}) {
    EXPECT_GE(stats(samples(d, 0.0)).count, 40) << "too few usable points at " << d << " m";
  }
}

// The table of docs/controller.md, and the thresholds that the medians give.
TEST_F(ThresholdDerivation, ReferenceSituationsAtRest) {
  struct Row {
    const char* what;
    double distance;
    double configured;  // the boundary of the configured thresholds
  };
  const Row rows[] = {
      {"f begins to fall", kFBegins, params_->delta_th_f * (1.0 - params_->epsilon_f)},
      {"f = 0", kFZero, params_->delta_th_f * (1.0 + params_->epsilon_f)},
      {"m begins to fall", kMBegins, params_->delta_th * (1.0 - params_->epsilon)},
      {"m = 0", kMZero, params_->delta_th * (1.0 + params_->epsilon)},
      {"sensor range", kSensorRange, 0.0},
  };
  std::printf("%-18s %8s %8s %8s %8s %4s %12s %10s\n", "situation", "d [m]", "median", "min", "max", "n",
              "configured", "at [m]");
  double median[4] = {};
  for (std::size_t i = 0; i < std::size(rows); ++i) {
    const Row& row = rows[i];
    const Stats s = stats(samples(row.distance, 0.0));
    if (i < 4) median[i] = s.median;
    const double at = row.configured > 0.0 ? boundary_distance(row.configured, 0.0) : 0.0;
    std::printf("%-18s %8.2f %8.3f %8.3f %8.3f %4d %12.3f %10.3f\n", row.what, row.distance, s.median, s.min,
                s.max, s.count, row.configured, at);
    if (row.configured > 0.0) {
      // The configured boundary lies within the rounding of the derivation.
      EXPECT_NEAR(at, row.distance, kDistanceTolerance) << row.what;
    }
  }
  const double delta_th_f = 0.5 * (median[0] + median[1]);
  const double delta_th = 0.5 * (median[2] + median[3]);
  std::printf("unrounded: delta_th_f %.4f epsilon_f %.4f delta_th %.4f epsilon %.4f\n", delta_th_f,
              (median[1] - median[0]) / (median[0] + median[1]), delta_th,
              (median[3] - median[2]) / (median[2] + median[3]));
  std::printf("configured: delta_th_f %g epsilon_f %g delta_th %g epsilon %g\n", params_->delta_th_f,
              params_->epsilon_f, params_->delta_th, params_->epsilon);
}

// The levels of Table I at and between the reference distances, for the median point.
TEST_F(ThresholdDerivation, LevelsOfTheMedianPointAtRest) {
  const auto median = [](double d) { return stats(samples(d, 0.0)).median; };
  EXPECT_EQ(m_of(median(kFBegins)), 1.0);
  EXPECT_EQ(f_of(median(kFBegins)), 1.0);
  EXPECT_EQ(level_of(median(kFBegins)), DangerLevel::kLow);

  const double f_band = f_of(median(0.5 * (kFBegins + kFZero)));
  EXPECT_GT(f_band, 0.0);
  EXPECT_LT(f_band, 1.0);
  EXPECT_EQ(level_of(median(0.5 * (kFBegins + kFZero))), DangerLevel::kMedium);

  EXPECT_EQ(f_of(median(kFZero)), 0.0);
  EXPECT_EQ(m_of(median(kFZero)), 1.0);
  EXPECT_EQ(level_of(median(kFZero)), DangerLevel::kMedium);

  EXPECT_EQ(m_of(median(kMBegins)), 1.0);
  EXPECT_EQ(f_of(median(kMBegins)), 0.0);
  EXPECT_EQ(level_of(median(kMBegins)), DangerLevel::kMedium);

  const double m_band = m_of(median(0.5 * (kMBegins + kMZero)));
  EXPECT_GT(m_band, 0.0);
  EXPECT_LT(m_band, 1.0);
  EXPECT_EQ(level_of(median(0.5 * (kMBegins + kMZero))), DangerLevel::kHigh);

  EXPECT_EQ(m_of(median(kMZero)), 0.0);
  EXPECT_EQ(level_of(median(kMZero)), DangerLevel::kHigh);
}

// At the sensors' range, with the robot at rest, no pose and no direction leaves the lowest level: the
// thresholds must not turn every valid reading into a release, which the paper's values do here.
TEST_F(ThresholdDerivation, SensorRangeAtRestIsLowEverywhere) {
  const Stats s = stats(samples(kSensorRange, 0.0));
  EXPECT_EQ(level_of(s.max), DangerLevel::kLow) << "largest CDF at " << kSensorRange << " m: " << s.max;
  EXPECT_LT(s.max, params_->delta_th_f * (1.0 - params_->epsilon_f));
}

// Where the boundaries fall when the forearm moves towards the point (printed for docs/controller.md).
TEST_F(ThresholdDerivation, BoundariesMoveOutWithSpeed) {
  const double boundary[4] = {
      params_->delta_th_f * (1.0 - params_->epsilon_f), params_->delta_th_f * (1.0 + params_->epsilon_f),
      params_->delta_th * (1.0 - params_->epsilon), params_->delta_th * (1.0 + params_->epsilon)};
  std::printf("%-10s %12s %10s %12s %10s\n", "v [m/s]", "f begins", "f = 0", "m begins", "m = 0");
  double previous[4] = {};
  for (const double speed : {0.0, 0.25, 1.0}) {
    double at[4];
    for (int i = 0; i < 4; ++i) at[i] = boundary_distance(boundary[i], speed);
    std::printf("%-10.2f %12.3f %10.3f %12.3f %10.3f\n", speed, at[0], at[1], at[2], at[3]);
    for (int i = 0; i < 4; ++i) {
      // Each boundary lies farther out the faster the link comes, and the order of the levels stays.
      if (speed > 0.0) {
        EXPECT_GT(at[i], previous[i]) << "boundary " << i << " at " << speed << " m/s";
      }
      if (i > 0) {
        EXPECT_LT(at[i], at[i - 1]) << "boundary " << i << " at " << speed << " m/s";
      }
      previous[i] = at[i];
    }
  }
}

TEST_F(ThresholdDerivation, ShippedConfigurationUsesTheDerivedFile) {
  const std::string file = config::testing::write_yaml(
      "derived-only.yaml", "controller:\n  thresholds: " + kSourceDir + "/config/thresholds/derived.yaml\n");
  const ControllerParams derived = config::load_controller_params(file);
  EXPECT_EQ(params_->delta_th, derived.delta_th);
  EXPECT_EQ(params_->epsilon, derived.epsilon);
  EXPECT_EQ(params_->delta_th_f, derived.delta_th_f);
  EXPECT_EQ(params_->epsilon_f, derived.epsilon_f);
}

TEST_F(ThresholdDerivation, PaperPresetHoldsThePaperValues) {
  const std::string file = config::testing::write_yaml(
      "paper-only.yaml", "controller:\n  thresholds: " + kSourceDir + "/config/thresholds/paper.yaml\n");
  const ControllerParams paper = config::load_controller_params(file);
  EXPECT_EQ(paper.delta_th, 11.5);
  EXPECT_EQ(paper.epsilon, 0.15);
  EXPECT_EQ(paper.delta_th_f, 7.5);
  EXPECT_EQ(paper.epsilon_f, 0.25);
  // On this project's field the paper's values hold the orientation task released at the sensors' range.
  const Stats s = stats(samples(kSensorRange, 0.0));
  EXPECT_GE(s.median, paper.delta_th_f * (1.0 - paper.epsilon_f));
}

}  // namespace
}  // namespace cellguard::control
