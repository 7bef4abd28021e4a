// The cell model's classification of readings (docs/architecture.md section 5): each rule with a beam cast
// against the model of config/cellguard.yaml, and the rules themselves on hand-built expected beams.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "control/beam_model.hpp"
#include "control/detection.hpp"
#include "control/kinematics.hpp"
#include "daemon/config/cell_config.hpp"

namespace cellguard::control {
namespace {

DetectionParams model_params() {
  DetectionParams params;
  params.mode = DetectionMode::kModel;
  return params;
}

// A beam whose five rays all meet `target` at `range`.
ExpectedBeam uniform_beam(double range, BeamTarget target) {
  ExpectedBeam beam;
  beam.range.fill(range);
  beam.target.fill(target);
  beam.nearest_m = range;
  beam.nearest_target = target;
  beam.farthest_m = range;
  return beam;
}

ExpectedBeam free_beam() { return uniform_beam(kNoHit, BeamTarget::kNothing); }

SpotDistance valid(double d, double sigma = 0.005) { return {ReadingKind::kValid, d, sigma}; }

TEST(ReadingRules, AReadingOnAFreeBeamIsAPerson) {
  const ReadingVerdict v = classify_reading(model_params(), valid(0.55), free_beam(), PointFate::kNoReading);
  EXPECT_EQ(v.fate, PointFate::kCounted);
  EXPECT_EQ(v.distance, 0.55);
  EXPECT_FALSE(v.forced);
}

TEST(ReadingRules, AboutTheExpectedRangeIsTheCellAndShorterIsAPerson) {
  const DetectionParams params = model_params();
  const double sigma = 0.01;
  const double margin = explained_margin(params, sigma);
  EXPECT_NEAR(margin, 3.0 * std::sqrt(0.01 * 0.01 + 0.01 * 0.01), 1e-15);
  const ExpectedBeam table = uniform_beam(0.60, BeamTarget::kObstacle);
  for (double d : {0.60 - 0.99 * margin, 0.60, 0.60 + 0.99 * margin}) {
    EXPECT_EQ(classify_reading(params, valid(d, sigma), table, PointFate::kKnownObstacle).fate,
              PointFate::kKnownObstacle)
        << d;
  }
  EXPECT_EQ(
      classify_reading(params, valid(0.60 - 1.01 * margin, sigma), table, PointFate::kKnownObstacle).fate,
      PointFate::kCounted);
  // The robot's own link explains a reading the same way.
  EXPECT_EQ(
      classify_reading(params, valid(0.45, sigma), uniform_beam(0.45, BeamTarget::kRobot), PointFate::kSelf)
          .fate,
      PointFate::kSelf);
}

TEST(ReadingRules, TheMarginGrowsWithTheReadingsUncertainty) {
  const DetectionParams params = model_params();
  const ExpectedBeam table = uniform_beam(0.70, BeamTarget::kObstacle);
  // 5 cm short: a person for a precise reading, the table for a noisy one (far readings are less certain).
  EXPECT_EQ(classify_reading(params, valid(0.65, 0.003), table, PointFate::kKnownObstacle).fate,
            PointFate::kCounted);
  EXPECT_EQ(classify_reading(params, valid(0.65, 0.02), table, PointFate::kKnownObstacle).fate,
            PointFate::kKnownObstacle);
}

TEST(ReadingRules, BeyondAFixtureIsUnexplainedAndCounts) {
  // A hand inside a fixture's (solid) hull reads farther than the hull's surface: not the cell.
  const ReadingVerdict v = classify_reading(
      model_params(), valid(0.50), uniform_beam(0.40, BeamTarget::kObstacle), PointFate::kKnownObstacle);
  EXPECT_EQ(v.fate, PointFate::kCounted);
  EXPECT_EQ(v.distance, 0.50);
}

TEST(ReadingRules, BeyondTheRobotItselfIsOccluded) {
  const ReadingVerdict v =
      classify_reading(model_params(), valid(0.60), uniform_beam(0.35, BeamTarget::kRobot), PointFate::kSelf);
  EXPECT_EQ(v.fate, PointFate::kOccluded);
}

TEST(ReadingRules, ABeamTheRobotBlocksInsideTheMinimumRangeIsOccludedWhateverItReads) {
  // A link 4 cm in front of the spot reads like 0.45 m (fold-back alias), or like the fold-back zone.
  const ExpectedBeam blocked = uniform_beam(0.04, BeamTarget::kRobot);
  const DetectionParams params = model_params();
  for (const SpotDistance& r : {valid(0.45), SpotDistance{ReadingKind::kMinimumRange, 0.20, 0.005},
                                SpotDistance{ReadingKind::kImplausibleJump, 0.70, 0.02}}) {
    const ReadingVerdict v = classify_reading(params, r, blocked, PointFate::kCounted);
    EXPECT_EQ(v.fate, PointFate::kOccluded);
    EXPECT_FALSE(v.forced);
  }
  // A fixture inside the minimum range is the cell.
  EXPECT_EQ(
      classify_reading(params, valid(0.45), uniform_beam(0.05, BeamTarget::kObstacle), PointFate::kCounted)
          .fate,
      PointFate::kKnownObstacle);
}

TEST(ReadingRules, AnUnexplainedFoldBackCountsAtDmin) {
  const DetectionParams params = model_params();
  for (const ExpectedBeam& beam : {free_beam(), uniform_beam(0.6, BeamTarget::kObstacle)}) {
    const ReadingVerdict v =
        classify_reading(params, {ReadingKind::kMinimumRange, 0.20, 0.005}, beam, PointFate::kNoReading);
    EXPECT_EQ(v.fate, PointFate::kCounted);
    EXPECT_TRUE(v.forced);
    EXPECT_EQ(v.distance, params.d_min);
    // A valid reading below d_min too.
    const ReadingVerdict below = classify_reading(params, valid(0.12), beam, PointFate::kNoReading);
    EXPECT_TRUE(below.forced);
    EXPECT_EQ(below.distance, params.d_min);
  }
}

TEST(ReadingRules, ABlockerOfTheReadingLagExplainsAMinimumRangeButNothingInFrontOfTheCell) {
  const DetectionParams params = model_params();
  const SpotDistance fold_back{ReadingKind::kMinimumRange, 0.20, 0.005};
  const ExpectedBeam table = uniform_beam(0.30, BeamTarget::kObstacle);  // the arm has moved away
  const RecentNearest touching{0.21, BeamTarget::kObstacle};             // a few cycles ago
  EXPECT_EQ(classify_reading(params, fold_back, table, PointFate::kKnownObstacle).fate, PointFate::kCounted);
  EXPECT_EQ(classify_reading(params, fold_back, table, PointFate::kKnownObstacle, touching).fate,
            PointFate::kKnownObstacle);
  EXPECT_EQ(classify_reading(params, fold_back, table, PointFate::kSelf, {0.10, BeamTarget::kRobot}).fate,
            PointFate::kOccluded);
  // A recent range beyond d_min + margin changes nothing, and the "in front of the cell" rule keeps
  // comparing with this cycle's beam: a person at the range the table had before still counts.
  EXPECT_EQ(
      classify_reading(params, fold_back, table, PointFate::kKnownObstacle, {0.26, BeamTarget::kObstacle})
          .fate,
      PointFate::kCounted);
  EXPECT_EQ(
      classify_reading(params, valid(0.24), table, PointFate::kKnownObstacle, {0.24, BeamTarget::kObstacle})
          .fate,
      PointFate::kCounted);
}

TEST(ReadingRules, TheReadingLagSpansWholeControlPeriods) {
  EXPECT_EQ(reading_lag_cycles(0.060, 0.004), 15);
  EXPECT_EQ(reading_lag_cycles(0.061, 0.004), 16);
  EXPECT_EQ(reading_lag_cycles(0.060, 0.002), 30);
  EXPECT_EQ(reading_lag_cycles(0.5, 0.004), kExpectationHistory - 1);  // what the ring holds
  EXPECT_EQ(reading_lag_cycles(0.0, 0.004), 0);
  EXPECT_EQ(reading_lag_cycles(std::nan(""), 0.004), 0);
}

TEST(ReadingRules, AJumpIsTheCellOnlyWhenTheModelExplainsBothSides) {
  const DetectionParams params = model_params();
  const ExpectedBeam floor = uniform_beam(0.75, BeamTarget::kObstacle);
  const SpotDistance jump{ReadingKind::kImplausibleJump, 0.75, 0.02};
  // From the table's edge onto the floor: the expected range jumped too.
  EXPECT_EQ(classify_reading(params, jump, floor, PointFate::kKnownObstacle).fate, PointFate::kKnownObstacle);
  // From a person: may be a body that came inside the fold-back zone.
  const ReadingVerdict from_person = classify_reading(params, jump, floor, PointFate::kCounted);
  EXPECT_EQ(from_person.fate, PointFate::kCounted);
  EXPECT_TRUE(from_person.forced);
  // To a distance the model does not expect.
  const ReadingVerdict unexplained =
      classify_reading(params, {ReadingKind::kImplausibleJump, 0.50, 0.01}, floor, PointFate::kKnownObstacle);
  EXPECT_TRUE(unexplained.forced);
}

TEST(ReadingRules, FaultsAndNothingInRangeKeepTheirMeaning) {
  const DetectionParams params = model_params();
  EXPECT_EQ(
      classify_reading(params, {ReadingKind::kFault, 0.0, 0.0}, free_beam(), PointFate::kNoReading).fate,
      PointFate::kFault);
  EXPECT_EQ(classify_reading(params, valid(std::nan("")), free_beam(), PointFate::kNoReading).fate,
            PointFate::kFault);
  EXPECT_EQ(classify_reading(params, {ReadingKind::kNothingInRange, 0.9, 0.05},
                             uniform_beam(0.5, BeamTarget::kObstacle), PointFate::kKnownObstacle)
                .fate,
            PointFate::kNoReading);
}

// The same rules with beams cast against the IRB 140 model and the cell of config/cellguard.yaml.
TEST(ReadingRules, AfterAPersonAtDminTheFoldBackRangeStillCountsAtDminUntilRuledOut) {
  DetectionParams params = model_params();
  params.fold_back_range = 0.6;
  const ReadingVerdict at_dmin{PointFate::kCounted, params.d_min, true};
  const ReadingVerdict person_far{PointFate::kCounted, 0.40, false};
  bool suspect = false;
  // Not suspected: a person reading is taken as it is.
  EXPECT_EQ(follow_fold_back(params, person_far, suspect).distance, 0.40);
  EXPECT_FALSE(suspect);
  // A person at d_min sets the suspicion; a later reading within the range counts at d_min, not forced.
  EXPECT_TRUE(follow_fold_back(params, at_dmin, suspect).forced);
  ASSERT_TRUE(suspect);
  const ReadingVerdict held = follow_fold_back(params, person_far, suspect);
  EXPECT_EQ(held.fate, PointFate::kCounted);
  EXPECT_EQ(held.distance, params.d_min);
  EXPECT_FALSE(held.forced);
  EXPECT_TRUE(suspect);
  // A fault and an occluded spot rule nothing out.
  EXPECT_EQ(follow_fold_back(params, {PointFate::kFault, 0.0, false}, suspect).fate, PointFate::kFault);
  EXPECT_TRUE(suspect);
  EXPECT_EQ(follow_fold_back(params, {PointFate::kOccluded, 0.45, false}, suspect).fate,
            PointFate::kOccluded);
  EXPECT_TRUE(suspect);
  // Each of these rules the fold-back out: nothing in range, the cell or the robot explains the reading, a
  // person beyond the range (then taken as it is).
  for (const ReadingVerdict clear :
       {ReadingVerdict{PointFate::kNoReading, 0.0, false},
        ReadingVerdict{PointFate::kKnownObstacle, 0.45, false}, ReadingVerdict{PointFate::kSelf, 0.45, false},
        ReadingVerdict{PointFate::kCounted, 0.65, false}}) {
    suspect = true;
    const ReadingVerdict v = follow_fold_back(params, clear, suspect);
    EXPECT_FALSE(suspect) << static_cast<int>(clear.fate);
    EXPECT_EQ(v.fate, clear.fate);
    EXPECT_EQ(v.distance, clear.distance);
  }
  // A fault sets it: a body may have come in while the spot could not see.
  suspect = false;
  follow_fold_back(params, {PointFate::kFault, 0.0, false}, suspect);
  EXPECT_TRUE(suspect);
  EXPECT_EQ(follow_fold_back(params, person_far, suspect).distance, params.d_min);
  // After a start or a reset nothing is ruled out yet.
  const SpotMemory fresh;
  EXPECT_TRUE(
      std::all_of(fresh.fold_back_suspect.begin(), fresh.fold_back_suspect.end(), [](bool s) { return s; }));
  // Off (range 0): neither a person at d_min nor a fault leaves a suspicion, and a left-over one is dropped.
  params.fold_back_range = 0.0;
  suspect = false;
  follow_fold_back(params, at_dmin, suspect);
  EXPECT_FALSE(suspect);
  follow_fold_back(params, {PointFate::kFault, 0.0, false}, suspect);
  EXPECT_FALSE(suspect);
  suspect = true;
  EXPECT_EQ(follow_fold_back(params, person_far, suspect).distance, 0.40);
  EXPECT_FALSE(suspect);
}

class CellModelDetection : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = config::load_cell_config(std::string(CELLGUARD_SOURCE_DIR) + "/config/cellguard.yaml");
    ASSERT_EQ(cell().detection.mode, DetectionMode::kModel);
    readings_.assign(cell().spots.spots.size(), SpotDistance{ReadingKind::kNothingInRange, 0.9, 0.05});
  }
  const CellModel& cell() const { return config_.cell; }
  void pose(const JointVector& q) {
    update_kinematics(cell().robot, q, JointVector::Zero(), data_);
    update_wire_segments(cell().wire, data_, segments_);
  }
  ExpectedBeam beam(int i) const {
    return expect_beam(cell().robot, cell().obstacles, data_, cell().spots.spots[i], cell().detection.beam);
  }
  DetectionResult evaluate() {
    DetectionResult result;
    evaluate_detections(cell(), data_, segments_, readings_, windows_, memory_, result);
    return result;
  }
  // The first spot whose whole beam meets `target` between the given ranges (kNothing: meets nothing).
  int find_spot(BeamTarget target, double min_range, double max_range) const {
    for (std::size_t i = 0; i < cell().spots.spots.size(); ++i) {
      const ExpectedBeam b = beam(static_cast<int>(i));
      const bool all_on_target =
          std::all_of(b.target.begin(), b.target.end(), [&](BeamTarget t) { return t == target; });
      if (!all_on_target) continue;
      if (target == BeamTarget::kNothing || (b.nearest_m >= min_range && b.farthest_m <= max_range)) {
        return static_cast<int>(i);
      }
    }
    return -1;
  }
  // The robot at q = 0 and a spot whose whole beam meets nothing there.
  int free_spot_at_zero_pose() {
    pose(JointVector::Zero());
    return find_spot(BeamTarget::kNothing, kNoHit, kNoHit);
  }
  // Searches a grid of arm poses for one in which a spot's whole beam meets `target` between the given
  // ranges; leaves the model in that pose.
  int find_view(BeamTarget target, double min_range, double max_range) {
    for (double q2 = -1.0; q2 <= 1.5; q2 += 0.25) {
      for (double q3 = -3.5; q3 <= 1.0; q3 += 0.25) {
        for (double q5 = -2.0; q5 <= 2.0; q5 += 0.5) {
          JointVector q;
          q << 0.0, q2, q3, 0.0, q5, 0.0;
          pose(q);
          const int i = find_spot(target, min_range, max_range);
          if (i >= 0) return i;
        }
      }
    }
    return -1;
  }

  config::CellConfig config_;
  KinematicsData data_;
  WireSegments segments_;
  DetectionWindows windows_;  // 250 Hz, no reading lag unless a test sets one
  SpotMemory memory_;
  std::vector<SpotDistance> readings_;
};

TEST_F(CellModelDetection, TheFloorAndTheTablesAreTheCellAndAReadingInFrontOfThemAPerson) {
  const int i = find_view(BeamTarget::kObstacle, 0.30, 0.75);
  ASSERT_GE(i, 0) << "no pose in which a spot looks at the floor or a table";
  const double expected = beam(i).range[0];
  readings_[i] = {ReadingKind::kValid, expected + 0.011, 0.006};  // noise just above the old 1 cm tolerance
  EXPECT_EQ(evaluate().fate[i], PointFate::kKnownObstacle);
  readings_[i] = {ReadingKind::kValid, expected - 0.12, 0.006};  // a hand above the fixture
  const DetectionResult r = evaluate();
  EXPECT_EQ(r.fate[i], PointFate::kCounted);
  EXPECT_EQ(r.count, 1);
  EXPECT_GT(r.cdf_n, 0.0);
}

TEST_F(CellModelDetection, ASpotLookingAtItsOwnRobotSeesItselfAndIsOccludedBehindIt) {
  const int i = find_view(BeamTarget::kRobot, 0.30, 0.70);
  ASSERT_GE(i, 0) << "no pose in which a spot sees the robot";
  const double expected = beam(i).range[0];
  readings_[i] = {ReadingKind::kValid, expected, 0.005};
  EXPECT_EQ(evaluate().fate[i], PointFate::kSelf);
  readings_[i] = {ReadingKind::kValid, expected + 0.2, 0.005};
  const DetectionResult behind = evaluate();
  EXPECT_EQ(behind.fate[i], PointFate::kOccluded);
  EXPECT_EQ(behind.occluded, 1);
  EXPECT_EQ(behind.count, 0);
  readings_[i] = {ReadingKind::kValid, expected - 0.1, 0.005};
  EXPECT_EQ(evaluate().fate[i], PointFate::kCounted);
}

TEST_F(CellModelDetection, AFoldBackOnAFreeBeamCountsAtDminAndNamesTheSpot) {
  const int i = free_spot_at_zero_pose();
  ASSERT_GE(i, 0);
  readings_[i] = {ReadingKind::kMinimumRange, cell().detection.d_min, 0.005};
  const DetectionResult r = evaluate();
  EXPECT_EQ(r.fate[i], PointFate::kCounted);
  EXPECT_EQ(r.forced_spot, i);
  ASSERT_EQ(r.count, 1);
  EXPECT_TRUE(r.point[0].forced);
}

TEST_F(CellModelDetection, ASteadyReadingAfterAMinimumRangeCountsAtDminOnlyWhenFoldBackSuspicionIsOn) {
  const int i = free_spot_at_zero_pose();
  ASSERT_GE(i, 0);
  config_.cell.detection.covered_hold = false;  // the fold-back suspicion alone (covered spots: below)
  for (const double range : {0.0, 0.6}) {
    config_.cell.detection.fold_back_range = range;
    memory_ = SpotMemory{};
    readings_[i] = {ReadingKind::kMinimumRange, cell().detection.d_min, 0.005};
    ASSERT_EQ(evaluate().forced_spot, i);
    // The body went nearer than the curve's peak (or away): the reading settles at 0.37 m.
    readings_[i] = valid(0.37);
    const DetectionResult r = evaluate();
    ASSERT_EQ(r.fate[i], PointFate::kCounted);
    EXPECT_EQ(r.forced_spot, -1) << "a steady reading is no new cause for a stop";
    ASSERT_EQ(r.count, 1);
    const double from_spot = (r.point[0].position - spot_origin(data_, cell().spots.spots[i])).norm();
    EXPECT_NEAR(from_spot, range > 0.0 ? cell().detection.d_min : 0.37, 1e-9) << range;
    // Nothing in range ends the suspicion: the next reading counts where it is.
    readings_[i] = {ReadingKind::kNothingInRange, 0.9, 0.05};
    EXPECT_EQ(evaluate().count, 0);
    readings_[i] = valid(0.37);
    const DetectionResult after = evaluate();
    ASSERT_EQ(after.count, 1);
    EXPECT_NEAR((after.point[0].position - spot_origin(data_, cell().spots.spots[i])).norm(), 0.37, 1e-9);
  }
}

TEST_F(CellModelDetection, AHandComingOntoASpotHoldsTheStopWhileThePersonIsStillSeenElsewhere) {
  pose(JointVector::Zero());
  std::vector<int> free;
  for (std::size_t k = 0; k < cell().spots.spots.size(); ++k) {
    const ExpectedBeam b = beam(static_cast<int>(k));
    if (std::all_of(b.target.begin(), b.target.end(), [](BeamTarget t) { return t == BeamTarget::kNothing; }))
      free.push_back(static_cast<int>(k));
  }
  ASSERT_GE(free.size(), 2u) << "two spots with a free beam at q = 0";
  // Spot j sees the person within reach of spot i (kCoveredReach), spot far one farther away.
  const int i = free[0];
  const auto point_at = [&](int k, double d) { return reconstruct_point(data_, cell().spots.spots[k], d); };
  const Vector3 origin_i = spot_origin(data_, cell().spots.spots[i]);
  int j = -1;
  int far = -1;
  for (std::size_t k = 1; k < free.size(); ++k) {
    const double from_i = (point_at(free[k], 0.7) - origin_i).norm();
    if (j < 0 && from_i < kCoveredReach - 0.1) j = free[k];
    if (far < 0 && from_i > kCoveredReach + 0.1) far = free[k];
  }
  ASSERT_GE(j, 0) << "a free spot that sees a point within reach of spot " << i;
  ASSERT_TRUE(cell().detection.covered_hold) << "the shipped configuration holds covered spots";
  const SpotDistance nothing{ReadingKind::kNothingInRange, 0.9, 0.05};
  // Spot i: a body at d_min, then closer on the fold-back branch (the reading rises), then at contact
  // (nothing in range); spot j sees the same person's torso at 0.7 m (beyond the fold-back range). Returns
  // the last cycle's result.
  const auto hand_onto_i = [&](bool others_see, int steady_cycles) {
    memory_ = SpotMemory{};
    readings_.assign(cell().spots.spots.size(), nothing);
    readings_[j] = others_see ? valid(0.7) : nothing;
    readings_[i] = {ReadingKind::kMinimumRange, cell().detection.d_min, 0.005};
    EXPECT_EQ(evaluate().forced_spot, i);
    readings_[i] = valid(0.35);
    evaluate();
    readings_[i] = valid(0.50);
    for (int k = 0; k <= steady_cycles; ++k) evaluate();
    readings_[i] = nothing;
    return evaluate();
  };
  const DetectionResult held = hand_onto_i(true, 0);
  EXPECT_EQ(held.fate[i], PointFate::kCounted);
  EXPECT_EQ(held.forced_spot, i) << "a hand on the sensor reads like an empty beam: the stop holds";
  for (int k = 0; k < 500; ++k) ASSERT_EQ(evaluate().forced_spot, i) << "still nothing, still someone there";
  readings_[j] = nothing;  // one cycle without the person does not end it
  EXPECT_EQ(evaluate().forced_spot, i);
  readings_[j] = valid(0.7);
  EXPECT_EQ(evaluate().forced_spot, i);
  readings_[j] = {ReadingKind::kFault, 0.0, 0.0};  // nor does a faulty spot, which may be seeing him
  for (int k = 0; k < 2 * windows_.cover_window_cycles; ++k) evaluate();
  readings_[j] = nothing;
  EXPECT_EQ(evaluate().forced_spot, i);
  readings_[j] = nothing;  // the person is gone from every beam for kCoverWindow: the spot is clear
  DetectionResult gone;
  for (int k = 0; k <= windows_.cover_window_cycles; ++k) gone = evaluate();
  EXPECT_EQ(gone.fate[i], PointFate::kNoReading);
  EXPECT_EQ(gone.forced_spot, -1);
  EXPECT_EQ(gone.count, 0);
  readings_[j] = valid(0.7);  // and stays clear when the person is seen again
  EXPECT_EQ(evaluate().forced_spot, -1);

  // Nobody seen elsewhere: nothing in range clears the spot after kCoverWindow.
  const auto cleared_after_window = [&](const DetectionResult& first) {
    if (first.forced_spot != i) return false;
    DetectionResult r;
    for (int k = 0; k < windows_.cover_window_cycles; ++k) r = evaluate();
    return r.forced_spot == -1;
  };
  EXPECT_TRUE(cleared_after_window(hand_onto_i(false, 0)));
  // Someone seen only farther than kCoveredReach from the covered spot does not keep it covered.
  ASSERT_GE(far, 0) << "a free spot that sees a point out of reach of spot " << i;
  const int near_one = j;
  j = far;
  EXPECT_TRUE(cleared_after_window(hand_onto_i(true, 0)));
  j = near_one;
  // A reading that stood still for longer than the window is a body that stays put, then drew away.
  EXPECT_EQ(hand_onto_i(true, windows_.cover_window_cycles + 1).forced_spot, -1);
  // A reading that appears in the band without a minimum range before it is where a body stands: no rise.
  memory_ = SpotMemory{};
  readings_.assign(cell().spots.spots.size(), nothing);
  readings_[j] = valid(0.7);
  readings_[i] = valid(0.50);
  evaluate();
  readings_[i] = nothing;
  EXPECT_EQ(evaluate().forced_spot, -1);
  // Another reading than nothing ends it.
  hand_onto_i(true, 0);
  readings_[i] = valid(0.7);
  EXPECT_EQ(evaluate().forced_spot, -1);
  // While the robot moves, the readings move with it: no hold.
  update_kinematics(cell().robot, JointVector::Zero(), JointVector::Constant(0.05), data_);
  EXPECT_EQ(hand_onto_i(true, 0).forced_spot, -1);
  pose(JointVector::Zero());
  // Off: the spot is clear.
  config_.cell.detection.covered_hold = false;
  EXPECT_EQ(hand_onto_i(true, 0).forced_spot, -1);
}

TEST(ReadingRules, ACoveredSpotIsOnlyOneThatWentFromNearStraightToNothing) {
  DetectionParams params;
  params.fold_back_range = 0.6;
  params.covered_hold = true;
  bool covered = false;
  const ReadingVerdict nothing{PointFate::kNoReading, 0.0, false};
  EXPECT_FALSE(covered_spot_rule(params, nothing, true, false, covered));  // no near reading before
  EXPECT_FALSE(covered_spot_rule(params, nothing, false, true, covered));  // not suspect
  EXPECT_TRUE(covered_spot_rule(params, nothing, true, true, covered));
  EXPECT_TRUE(covered_spot_rule(params, nothing, false, false, covered))
      << "stays covered while it reads nothing";
  EXPECT_FALSE(covered_spot_rule(params, {PointFate::kCounted, 0.7, false}, true, false, covered));
  EXPECT_FALSE(covered);
  EXPECT_FALSE(covered_spot_rule(params, {PointFate::kFault, 0.0, false}, true, true, covered));
  params.covered_hold = false;
  EXPECT_FALSE(covered_spot_rule(params, nothing, true, true, covered));
  params.covered_hold = true;
  params.fold_back_range = 0.0;
  EXPECT_FALSE(covered_spot_rule(params, nothing, true, true, covered));
}

TEST_F(CellModelDetection, TheSpotMemoryExplainsAJumpOffAnEdgeButNotAwayFromAPerson) {
  const int i = find_view(BeamTarget::kObstacle, 0.30, 0.75);
  ASSERT_GE(i, 0);
  const double expected = beam(i).range[0];
  readings_[i] = {ReadingKind::kValid, expected, 0.006};
  evaluate();  // the cell: remembered
  readings_[i] = {ReadingKind::kImplausibleJump, expected, 0.006};
  EXPECT_EQ(evaluate().fate[i], PointFate::kKnownObstacle);
  readings_[i] = {ReadingKind::kValid, expected - 0.15, 0.006};
  evaluate();  // a person: remembered
  readings_[i] = {ReadingKind::kImplausibleJump, expected, 0.006};
  const DetectionResult r = evaluate();
  EXPECT_EQ(r.fate[i], PointFate::kCounted);
  EXPECT_EQ(r.forced_spot, i);
}

TEST_F(CellModelDetection, AMinimumRangeStaysTheBlockerForTheReadingLagAfterTheArmMovesAway) {
  const int i = find_view(BeamTarget::kObstacle, 0.05, cell().detection.d_min);
  ASSERT_GE(i, 0);
  const JointVector touching = data_.q;
  // The arm moves away by one joint until the spot's beam is free or far.
  JointVector away = touching;
  for (double step = 0.1; step <= 1.0 && !(beam(i).nearest_m > 0.35); step += 0.1) {
    for (int joint : {1, 2, 4}) {
      for (double sign : {-1.0, 1.0}) {
        away = touching;
        away[joint] += sign * step;
        pose(away);
        if (beam(i).nearest_m > 0.35) break;
      }
      if (beam(i).nearest_m > 0.35) break;
    }
  }
  ASSERT_GT(beam(i).nearest_m, 0.35);
  pose(touching);
  readings_[i] = {ReadingKind::kMinimumRange, cell().detection.d_min, 0.005};
  windows_.reading_lag_cycles = reading_lag_cycles(cell().detection.reading_lag, 0.004);
  ASSERT_EQ(windows_.reading_lag_cycles, 15);
  EXPECT_EQ(evaluate().fate[i], PointFate::kKnownObstacle);
  // Away: the reading's value may still show the table for the reading lag.
  pose(away);
  for (int k = 0; k < windows_.reading_lag_cycles; ++k)
    EXPECT_EQ(evaluate().fate[i], PointFate::kKnownObstacle) << k;
  // Older than the reading lag: the minimum range is unexplained now, a person at d_min.
  const DetectionResult r = evaluate();
  EXPECT_EQ(r.fate[i], PointFate::kCounted);
  EXPECT_EQ(r.forced_spot, i);
  // Without a lag the same reading counts at once after the move.
  SpotMemory no_lag;
  DetectionResult at_once;
  pose(touching);
  evaluate_detections(cell(), data_, segments_, readings_, DetectionWindows{}, no_lag, at_once);
  ASSERT_EQ(at_once.fate[i], PointFate::kKnownObstacle);
  pose(away);
  evaluate_detections(cell(), data_, segments_, readings_, DetectionWindows{}, no_lag, at_once);
  EXPECT_EQ(at_once.fate[i], PointFate::kCounted);
}

TEST_F(CellModelDetection, PaperModeKeepsThePointFilter) {
  config_.cell.detection.mode = DetectionMode::kPaper;
  const int i = find_view(BeamTarget::kRobot, 0.30, 0.70);
  ASSERT_GE(i, 0);
  // Behind the robot: the model calls it occluded, the paper's filter counts the point (it is off the robot).
  readings_[i] = {ReadingKind::kValid, beam(i).range[0] + 0.3, 0.005};
  const DetectionResult r = evaluate();
  const Vector3 p = reconstruct_point(data_, cell().spots.spots[i], beam(i).range[0] + 0.3);
  const bool on_fixture = std::any_of(cell().obstacles.begin(), cell().obstacles.end(),
                                      [&](const ConvexPolytope& o) { return contains(o, p, 0.01); });
  if (!on_robot(cell().robot, data_, p, cell().detection.self_margin) && !on_fixture) {
    EXPECT_EQ(r.fate[i], PointFate::kCounted);
  } else {
    EXPECT_NE(r.fate[i], PointFate::kOccluded);
  }
}

}  // namespace
}  // namespace cellguard::control
