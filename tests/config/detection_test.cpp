#include "control/detection.hpp"

#include <gtest/gtest.h>

#include "control/kinematics.hpp"
#include "daemon/config/cell_config.hpp"

namespace cellguard::control {
namespace {

class Detection : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = config::load_cell_config(std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml");
    // These are the paper's point filter (detection.mode: paper); cell_model_detection_test.cpp has the
    // cell model's rules.
    config_.cell.detection.mode = DetectionMode::kPaper;
    q_ << 0.0, 0.3, -0.2, 0.0, 0.5, 0.0;
    qd_ << 0.4, -0.2, 0.3, 0.0, 0.0, 0.0;
    update_kinematics(cell().robot, q_, qd_, data_);
    update_wire_segments(cell().wire, data_, segments_);
    readings_.assign(cell().spots.spots.size(), SpotDistance{ReadingKind::kNothingInRange, 0.0});
  }
  const CellModel& cell() const { return config_.cell; }
  int spot_index(int id) const {
    for (std::size_t i = 0; i < cell().spots.spots.size(); ++i) {
      if (cell().spots.spots[i].id == id) return static_cast<int>(i);
    }
    return -1;
  }
  DetectionResult evaluate() {
    DetectionResult result;
    evaluate_detections(cell(), data_, segments_, readings_, result);
    return result;
  }

  config::CellConfig config_;
  JointVector q_;
  JointVector qd_;
  KinematicsData data_;
  WireSegments segments_;
  std::vector<SpotDistance> readings_;
};

TEST_F(Detection, ReconstructsThePointAlongTheSpotAxis) {
  const Spot& spot = cell().spots.spots[spot_index(3)];  // link_2, looking forward
  const Vector3 p = reconstruct_point(data_, spot, 0.5);
  EXPECT_NEAR((p - spot_origin(data_, spot)).norm(), 0.5, 1e-12);
  EXPECT_NEAR((p - spot_origin(data_, spot)).normalized().dot(spot_direction(data_, spot)), 1.0, 1e-12);
  // Eq. (7) written out with homogeneous matrices.
  const Eigen::Vector4d r =
      data_.frame[spot.frame].matrix() * spot.frame_to_spot.matrix() * Eigen::Vector4d(0, 0, 0.5, 1);
  EXPECT_TRUE(p.isApprox(r.head<3>(), 1e-12));
}

TEST_F(Detection, NothingInRangeGivesNoPointAndZeroDanger) {
  const DetectionResult r = evaluate();
  EXPECT_EQ(r.count, 0);
  EXPECT_EQ(r.cdf_n, 0.0);
  EXPECT_EQ(r.faults, 0);
  for (const Vector3& v : r.link_vector) EXPECT_TRUE(v.isZero());
}

TEST_F(Detection, AValidReadingEntersTheFieldAndItsLinkSum) {
  const int i = spot_index(3);
  readings_[i] = {ReadingKind::kValid, 0.4};
  const DetectionResult r = evaluate();
  ASSERT_EQ(r.count, 1);
  EXPECT_EQ(r.fate[i], PointFate::kCounted);
  const DetectedPoint& p = r.point[0];
  const FieldSample direct = danger_field(segments_.view(), p.position, cell().detection.gains);
  EXPECT_EQ(p.field.cdf, direct.cdf);
  EXPECT_EQ(r.cdf_n, direct.vector.norm());
  EXPECT_EQ(r.cdf_n_spot, i);
  EXPECT_TRUE(r.link_vector[2].isApprox(direct.vector));
}

TEST_F(Detection, LinkSumsAddThePointsOfEachLinkAndCdfNIsTheMaximum) {
  const int a = spot_index(3);  // link_2
  const int b = spot_index(5);  // link_2
  const int c = spot_index(9);  // link_3
  readings_[a] = {ReadingKind::kValid, 0.5};
  readings_[b] = {ReadingKind::kValid, 0.3};
  readings_[c] = {ReadingKind::kValid, 0.6};
  const DetectionResult r = evaluate();
  ASSERT_EQ(r.count, 3);
  Vector3 link2 = Vector3::Zero();
  double max_norm = 0.0;
  for (int k = 0; k < r.count; ++k) {
    if (r.point[k].frame == 2) link2 += r.point[k].field.vector;
    max_norm = std::max(max_norm, r.point[k].field.vector.norm());
  }
  EXPECT_TRUE(r.link_vector[2].isApprox(link2));
  EXPECT_FALSE(r.link_vector[3].isZero());
  EXPECT_EQ(r.cdf_n, max_norm);
}

TEST_F(Detection, PointsOnKnownObstaclesAreDropped) {
  // Spot 3 (link_2, looking forwards) looks down when the upper arm is tilted forward: a reading that ends
  // just below z = 0 lies in the floor's hull.
  const int i = spot_index(3);
  const Spot& spot = cell().spots.spots[i];
  // Find a distance that ends inside the floor slab, if this spot looks down at all; else pick another.
  const Vector3 dir = spot_direction(data_, spot);
  const Vector3 origin = spot_origin(data_, spot);
  ASSERT_LT(dir.z(), 0.0) << "test assumes the forward spot on the tilted upper arm looks down";
  const double to_floor = -origin.z() / dir.z();
  readings_[i] = {ReadingKind::kValid, to_floor + 0.02};
  const DetectionResult r = evaluate();
  EXPECT_EQ(r.fate[i], PointFate::kKnownObstacle);
  EXPECT_EQ(r.count, 0);
}

TEST_F(Detection, PointsOnTheRobotItselfAreDropped) {
  // Place the arm so that a spot looks at another part of the robot and read exactly that distance.
  int chosen = -1;
  double distance = 0.0;
  // Search arm poses until a spot's reading of some distance ends on the robot's own capsules.
  for (double q3 = -3.4; q3 <= 1.0 && chosen < 0; q3 += 0.2) {
    for (double q5 = -2.0; q5 <= 2.0 && chosen < 0; q5 += 0.5) {
      JointVector q;
      q << 0.0, 0.3, q3, 0.0, q5, 0.0;
      update_kinematics(cell().robot, q, JointVector::Zero(), data_);
      update_wire_segments(cell().wire, data_, segments_);
      for (std::size_t i = 0; i < cell().spots.spots.size() && chosen < 0; ++i) {
        for (double d = 0.25; d < 0.8; d += 0.005) {
          const Vector3 p = reconstruct_point(data_, cell().spots.spots[i], d);
          if (on_robot(cell().robot, data_, p, 0.0)) {
            chosen = static_cast<int>(i);
            distance = d;
            break;
          }
        }
      }
    }
  }
  ASSERT_GE(chosen, 0) << "no spot sees the robot in a folded pose";
  readings_[chosen] = {ReadingKind::kValid, distance};
  DetectionResult r = evaluate();
  EXPECT_EQ(r.fate[chosen], PointFate::kSelf);
  EXPECT_EQ(r.count, 0);
}

TEST_F(Detection, ReadingsBelowDminAndFoldBackAlwaysCountAtDmin) {
  const int i = spot_index(4);
  const Spot& spot = cell().spots.spots[i];
  readings_[i] = {ReadingKind::kMinimumRange, 0.0};
  DetectionResult r = evaluate();
  ASSERT_EQ(r.count, 1);
  EXPECT_TRUE(r.point[0].forced);
  EXPECT_TRUE(r.point[0].position.isApprox(reconstruct_point(data_, spot, cell().detection.d_min)));

  // A reading below d_min counts even where it would otherwise be filtered (here: the floor, when moved
  // down to touch it).
  readings_[i] = {ReadingKind::kValid, 0.05};
  r = evaluate();
  ASSERT_EQ(r.count, 1);
  EXPECT_TRUE(r.point[0].forced);
}

TEST_F(Detection, FaultsAreCountedAndNeverReadAsNoObstacle) {
  readings_[0] = {ReadingKind::kFault, 0.0};
  readings_[1] = {ReadingKind::kValid, std::numeric_limits<double>::quiet_NaN()};
  DetectionResult r = evaluate();
  EXPECT_EQ(r.faults, 2);
  EXPECT_EQ(r.fate[0], PointFate::kFault);
  EXPECT_EQ(r.fate[1], PointFate::kFault);
  // A frame shorter than the table: the missing spots are faults.
  DetectionResult short_frame;
  evaluate_detections(cell(), data_, segments_, std::span(readings_).first(10), short_frame);
  EXPECT_EQ(short_frame.faults, 2 + static_cast<int>(readings_.size()) - 10);
}

}  // namespace
}  // namespace cellguard::control
