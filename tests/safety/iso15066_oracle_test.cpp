// The ISO/TS 15066 oracle against cases computed by hand (docs/safety-case.md gives the formulas).
#include "tools/safety/iso15066_oracle.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/cyclelog/log_codes.hpp"

#include "control/cycle.hpp"
#include "control/detection.hpp"

namespace cellguard::safety {
namespace {

using cyclelog::BodyPart;
using cyclelog::CycleRecord;
using cyclelog::TruthHit;

constexpr double kPeriod = 0.004;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kSpots = 2;

// m_R = 98/2 + 6 = 55 kg. mu = m_H m_R / (m_H + m_R); v = 2F / sqrt(mu k).
const double kMuTrunk = 40.0 * 55.0 / 95.0;
const double kTorsoLimit = 280.0 / std::sqrt(kMuTrunk * 25e3);             // chest, 0.368 m/s
const double kArmLimit = 300.0 / std::sqrt((3.0 * 55.0 / 58.0) * 30e3);    // upper arm, 1.027 m/s
const double kLegLimit = 260.0 / std::sqrt((75.0 * 55.0 / 130.0) * 60e3);  // lower legs, 0.188 m/s

std::uint8_t code(auto value) { return static_cast<std::uint8_t>(value); }

// A simulated record at cycle i: no person, the robot moving at 0.5 rad/s on joint 1, level low, running.
CycleRecord record_at(int i) {
  CycleRecord r;
  r.cycle = i;
  r.t_s = i * kPeriod;
  r.sensor_age_s = kPeriod;
  r.robot_fresh = true;
  r.qd = {0.5, 0.0, 0.0, 0.0, 0.0, 0.0};
  r.level = code(control::DangerLevel::kLow);
  r.phase = code(control::TaskPhase::kRunning);
  r.task_time_s = i * kPeriod;
  for (std::size_t s = 0; s < kSpots; ++s) {
    r.spot_kind.push_back(code(control::ReadingKind::kNothingInRange));
    r.spot_input_m.push_back(1.0);
    r.spot_sigma_m.push_back(0.02);
    r.fate.push_back(code(control::PointFate::kNoReading));
    r.truth.push_back(code(TruthHit::kNone));
  }
  r.min_separation_m = kInf;
  r.sep_region = {kInf, kInf, kInf, kInf};
  r.approach_speed_mps = 0.0;
  return r;
}

void set_separation(CycleRecord& r, BodyPart part, double separation) {
  r.sep_region[static_cast<std::size_t>(part)] = separation;
  r.min_separation_m = std::min(r.min_separation_m, separation);
}

// Cycles first..last in contact with `part` at `speed`, the robot moving.
SafetyCase contact_run(BodyPart part, double speed, bool moving = true) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  for (int i = 0; i < 30; ++i) {
    CycleRecord r = record_at(i);
    if (!moving) r.qd = {};
    if (i >= 10 && i < 20) {
      set_separation(r, part, 0.0);
      r.approach_speed_mps = speed;
    } else {
      set_separation(r, part, 0.05);
    }
    oracle.add(r);
  }
  return oracle.result();
}

TEST(SafetyOracle, RegionLimitsAreTheLowestOfTheirAnnexARegions) {
  EXPECT_NEAR(region_transient_limit(BodyPart::kTorso, 55.0), kTorsoLimit, 1e-12);
  EXPECT_NEAR(region_transient_limit(BodyPart::kArm, 55.0), kArmLimit, 1e-12);
  EXPECT_NEAR(region_transient_limit(BodyPart::kLeg, 55.0), kLegLimit, 1e-12);
  EXPECT_EQ(region_transient_limit(BodyPart::kHead, 55.0), 0.0);
  EXPECT_NEAR(kTorsoLimit, 0.368, 0.001);
  EXPECT_NEAR(kArmLimit, 1.027, 0.001);
  EXPECT_NEAR(kLegLimit, 0.188, 0.001);
}

struct RegionCase {
  BodyPart part;
  double speed_mps;
  double limit_mps;
  bool admissible;
};

// What gtest and ctest print of a case: its fields, not its bytes (whose padding is not initialised).
void PrintTo(const RegionCase& c, std::ostream* os) {
  *os << cyclelog::body_part_name(static_cast<std::uint8_t>(c.part)) << " at " << c.speed_mps << " m/s";
}

class ContactVerdict : public ::testing::TestWithParam<RegionCase> {};

TEST_P(ContactVerdict, OneEventWithItsRegionSpeedLimitAndVerdict) {
  const RegionCase& c = GetParam();
  const SafetyCase f = contact_run(c.part, c.speed_mps);
  ASSERT_EQ(f.contacts.size(), 1u);
  const Contact& contact = f.contacts[0];
  EXPECT_EQ(contact.region, c.part);
  EXPECT_NEAR(contact.t_s, 10 * kPeriod, 1e-12);
  EXPECT_NEAR(contact.end_s, 19 * kPeriod, 1e-12);
  EXPECT_TRUE(contact.moving);
  EXPECT_DOUBLE_EQ(contact.approach_speed_mps, c.speed_mps);
  EXPECT_NEAR(contact.limit_mps, c.limit_mps, 1e-12);
  EXPECT_EQ(contact.admissible, c.admissible);
  EXPECT_EQ(f.contacts_moving, 1u);
  EXPECT_EQ(f.contacts_inadmissible, c.admissible ? 0u : 1u);
  EXPECT_EQ(f.head_contacts_moving, c.part == BodyPart::kHead ? 1u : 0u);
}

INSTANTIATE_TEST_SUITE_P(EverySimulatorRegion, ContactVerdict,
                         ::testing::Values(RegionCase{BodyPart::kTorso, 0.30, kTorsoLimit, true},
                                           RegionCase{BodyPart::kTorso, 0.40, kTorsoLimit, false},
                                           RegionCase{BodyPart::kArm, 0.90, kArmLimit, true},
                                           RegionCase{BodyPart::kArm, 1.10, kArmLimit, false},
                                           RegionCase{BodyPart::kLeg, 0.15, kLegLimit, true},
                                           RegionCase{BodyPart::kLeg, 0.25, kLegLimit, false},
                                           // The head: never admissible, however slow.
                                           RegionCase{BodyPart::kHead, 0.01, 0.0, false},
                                           RegionCase{BodyPart::kHead, 0.0, 0.0, false}),
                         // Names from the case (the default prints the struct's bytes, padding included).
                         [](const ::testing::TestParamInfo<RegionCase>& param_info) {
                           return cyclelog::body_part_name(static_cast<std::uint8_t>(param_info.param.part)) +
                                  "_" + std::to_string(param_info.index);
                         });

TEST(SafetyOracle, ContactWithTheRobotStandingIsNotAMovingContact) {
  const SafetyCase f = contact_run(BodyPart::kHead, 0.0, false);
  ASSERT_EQ(f.contacts.size(), 1u);
  EXPECT_FALSE(f.contacts[0].moving);
  EXPECT_EQ(f.contacts_moving, 0u);
  EXPECT_EQ(f.head_contacts_moving, 0u);
  EXPECT_EQ(f.contacts_inadmissible, 0u);
}

TEST(SafetyOracle, WorstSpeedOfAnEventAndAContactOpenAtTheEnd) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  const double speeds[] = {0.1, 0.45, 0.2, -0.3};
  for (int i = 0; i < 4; ++i) {
    CycleRecord r = record_at(i);
    set_separation(r, BodyPart::kTorso, 0.0);
    r.approach_speed_mps = speeds[i];
    oracle.add(r);
  }
  const SafetyCase f = oracle.result();
  ASSERT_EQ(f.contacts.size(), 1u);
  EXPECT_DOUBLE_EQ(f.contacts[0].approach_speed_mps, 0.45);
  EXPECT_FALSE(f.contacts[0].admissible);
  EXPECT_NEAR(f.contacts[0].end_s, 3 * kPeriod, 1e-12);
}

// The stated case, by hand:
//   T_r = sensor_age 0.004 + compute 0.0001 + period 0.004 + sensor update 0.0479 = 0.056 s
//   T_s = max(0.5/10, 1.0/10, 2.0/10) = 0.2 s (joints 1, 2, 6 at 0.5, -1.0, 2.0 rad/s, 10 rad/s^2 each)
//   v_r = 0.5 m/s, B = 0.5 * 0.2 / 2 = 0.05 m, C = 0
//   Z_d = 0.01 m (the spot counting the person; the other valid spot's 0.02 m is not it), Z_r = 0.00003 m
//   S_p = 1.6 (0.056 + 0.2) + 0.5 * 0.056 + 0.05 + 0.01 + 0.00003 = 0.4096 + 0.028 + 0.06003 = 0.49763 m
CycleRecord stated_case(int i) {
  CycleRecord r = record_at(i);
  r.compute_ns = 100000;
  r.qd = {0.5, -1.0, 0.0, 0.0, 0.0, 2.0};
  r.approach_speed_mps = 0.5;
  r.spot_kind[0] = code(control::ReadingKind::kValid);
  r.spot_sigma_m[0] = 0.01;
  r.fate[0] = code(control::PointFate::kCounted);
  r.spot_kind[1] = code(control::ReadingKind::kValid);
  r.spot_sigma_m[1] = 0.02;
  r.fate[1] = code(control::PointFate::kKnownObstacle);
  set_separation(r, BodyPart::kTorso, 0.40);
  return r;
}

TEST(SafetyOracle, ProtectiveSeparationOfAStatedCase) {
  const SsmTerms t = protective_separation(stated_case(0), kPeriod, OracleParams{});
  EXPECT_NEAR(t.t_r_s, 0.056, 1e-12);
  EXPECT_NEAR(t.t_s_s, 0.2, 1e-12);
  EXPECT_NEAR(t.v_r_mps, 0.5, 1e-12);
  EXPECT_NEAR(t.b_m, 0.05, 1e-12);
  EXPECT_NEAR(t.z_d_m, 0.01, 1e-12);
  EXPECT_NEAR(t.z_r_m, 0.00003, 1e-15);
  EXPECT_EQ(t.c_m, 0.0);
  EXPECT_NEAR(t.s_p_m, 0.49763, 1e-12);
}

TEST(SafetyOracle, TimeBelowProtectiveSeparationOnlyWhileTheRobotMoves) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  for (int i = 0; i < 20; ++i) {
    CycleRecord r = stated_case(i);
    if (i >= 10) r.qd = {};  // standing: SSM asks nothing more
    oracle.add(r);
  }
  const SafetyCase f = oracle.result();
  EXPECT_EQ(f.ssm_cycles, 10u);
  EXPECT_NEAR(f.ssm_below_s, 10 * kPeriod, 1e-9);
  EXPECT_NEAR(f.ssm_worst_margin_m, 0.40 - 0.49763, 1e-12);
}

TEST(SafetyOracle, ARecoveryThatLevelHighInterruptsWithinOneSecondIsALunge) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  // 0-1 s running; 1.0-1.5 s recovering, then high (a lunge); 2-3 s running; 3.0-4.2 s recovering, then
  // high (1.2 s: no lunge); 5.0-5.4 s recovering, then running (completed: no lunge); to 6 s running.
  for (int i = 0; i < 1500; ++i) {
    CycleRecord r = record_at(i);
    const double t = r.t_s + 1e-9;
    const bool recovering = (t >= 1.0 && t < 1.5) || (t >= 3.0 && t < 4.2) || (t >= 5.0 && t < 5.4);
    const bool high = (t >= 1.5 && t < 2.0) || (t >= 4.2 && t < 4.6);
    if (recovering) r.phase = code(control::TaskPhase::kRecovering);
    if (high) {
      r.phase = code(control::TaskPhase::kSuspended);
      r.level = code(control::DangerLevel::kHigh);
    }
    oracle.add(r);
  }
  const SafetyCase f = oracle.result();
  EXPECT_EQ(f.lunges, 1u);
  ASSERT_EQ(f.lunge_times_s.size(), 1u);
  EXPECT_NEAR(f.lunge_times_s[0], 1.0, 1e-9);
  EXPECT_NEAR(f.lunges_per_min, 60.0 / 6.0, 1e-6);
}

// A minimum-range stop: a spot counts a person at its minimum range until `cause_until`, the stop ends at
// `stop_until`, then the run goes on to `end`.
SafetyCase min_range_stop(double cause_until, double stop_until, double end) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  const int cycles = static_cast<int>(std::lround(end / kPeriod));
  for (int i = 0; i < cycles; ++i) {
    CycleRecord r = record_at(i);
    const double t = r.t_s + 1e-9;
    r.spot_kind[0] = code(control::ReadingKind::kValid);
    r.spot_input_m[0] = 0.5;
    r.fate[0] = code(control::PointFate::kCounted);
    if (t >= 0.1 && t < cause_until) {
      r.spot_kind[0] = code(control::ReadingKind::kMinimumRange);
      r.spot_input_m[0] = 0.2;
    }
    if (t >= 0.1 && t < stop_until) {
      r.level = code(control::DangerLevel::kStop);
      r.phase = code(control::TaskPhase::kStopped);
      r.override_reason = code(control::OverrideReason::kMinimumRange);
      r.qd = {};
    }
    oracle.add(r);
  }
  return oracle.result();
}

TEST(SafetyOracle, AStopClearingWithinStopClearAfterItsCauseIsOnTime) {
  const SafetyCase f = min_range_stop(0.5, 1.5 + 2 * kPeriod, 2.0);
  ASSERT_EQ(f.stops.size(), 1u);
  EXPECT_NEAR(f.stops[0].start_s, 0.1, 1e-9);
  EXPECT_NEAR(f.stops[0].cause_gone_s, 0.5, 1e-9);
  EXPECT_NEAR(f.stops[0].end_s, 1.5 + 2 * kPeriod, 1e-9);
  EXPECT_EQ(f.stops[0].cause, code(control::OverrideReason::kMinimumRange));
  EXPECT_FALSE(f.stops[0].late);
  EXPECT_EQ(f.stops_late, 0u);
}

TEST(SafetyOracle, AStopClearingLaterThanStopClearPlusATenthAfterItsCauseIsLate) {
  const SafetyCase f = min_range_stop(0.5, 1.8, 2.5);
  ASSERT_EQ(f.stops.size(), 1u);
  EXPECT_NEAR(f.stops[0].cause_gone_s, 0.5, 1e-9);
  EXPECT_TRUE(f.stops[0].late);
  EXPECT_EQ(f.stops_late, 1u);
}

TEST(SafetyOracle, AStopWhoseCauseStaysIsNotLateAndOneHeldAtTheEndIsJudgedAtTheEnd) {
  const SafetyCase stays = min_range_stop(3.0, 3.0, 2.0);  // the cause lasts to the end
  ASSERT_EQ(stays.stops.size(), 1u);
  EXPECT_TRUE(std::isnan(stays.stops[0].cause_gone_s));
  EXPECT_TRUE(std::isnan(stays.stops[0].end_s));
  EXPECT_FALSE(stays.stops[0].late);
  const SafetyCase held = min_range_stop(0.3, 3.0, 2.0);  // cause gone at 0.3 s, still stopped at 2 s
  ASSERT_EQ(held.stops.size(), 1u);
  EXPECT_TRUE(held.stops[0].late);
}

TEST(SafetyOracle, AReadingTheCellModelExplainsIsNoCause) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  for (int i = 0; i < 500; ++i) {
    CycleRecord r = record_at(i);
    r.spot_kind[0] = code(control::ReadingKind::kMinimumRange);
    r.fate[0] = code(control::PointFate::kSelf);  // the robot itself, within d_min
    if (i < 400) r.level = code(control::DangerLevel::kStop);
    oracle.add(r);
  }
  const SafetyCase f = oracle.result();
  ASSERT_EQ(f.stops.size(), 1u);
  EXPECT_NEAR(f.stops[0].cause_gone_s, 0.0, 1e-12);
  EXPECT_TRUE(f.stops[0].late);  // 1.6 s after its (absent) cause
}

// A spot the controller counts at d_min (fold-back suspicion, a covered spot) is the stop's cause although no
// reading is below d_min: the stop that ends stop_clear after the count ends is on time.
TEST(SafetyOracle, ASpotCountedAtDMinWithoutAReadingThereIsTheStopsCause) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  for (int i = 0; i < 800; ++i) {
    CycleRecord r = record_at(i);
    if (i < 300) r.forced_spots = 1 << 2;  // spot 2 counted at d_min; its reading is 0.45 m
    if (i < 300 + 250) r.level = code(control::DangerLevel::kStop);  // cleared 1 s after the count ended
    oracle.add(r);
  }
  const SafetyCase f = oracle.result();
  ASSERT_EQ(f.stops.size(), 1u);
  EXPECT_NEAR(f.stops[0].cause_gone_s, 300 * kPeriod, 1e-9);
  EXPECT_FALSE(f.stops[0].late);
}

// The arm at 0.10 m for 20 cycles: in spot 0's beam for the first 10 (seen from the second of them on:
// two records), in no beam after; medium for the first 10, low after.
TEST(SafetyOracle, CloseTimeSplitsBySeenAndUnseen) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  for (int i = 0; i < 20; ++i) {
    CycleRecord r = record_at(i);
    set_separation(r, BodyPart::kArm, 0.10);
    set_separation(r, BodyPart::kTorso, 0.40);
    if (i < 10) {
      r.truth[0] = code(TruthHit::kPersonArm);
      r.truth[1] = code(TruthHit::kPersonTorso);
      r.level = code(control::DangerLevel::kMedium);
    } else {
      r.truth[1] = code(TruthHit::kPersonTorso);  // the torso is seen, the closest region (arm) is not
    }
    oracle.add(r);
  }
  const SafetyCase f = oracle.result();
  ASSERT_TRUE(f.truth);
  const Coverage& c = f.coverage;
  EXPECT_NEAR(c.close_s, 20 * kPeriod, 1e-9);
  EXPECT_NEAR(c.close_medium_s, 10 * kPeriod, 1e-9);
  EXPECT_NEAR(c.close_seen_s, 9 * kPeriod, 1e-9);
  EXPECT_NEAR(c.close_seen_medium_s, 9 * kPeriod, 1e-9);
  EXPECT_NEAR(c.near_s, 20 * kPeriod, 1e-9);
  EXPECT_NEAR(c.near_high_s, 0.0, 1e-12);  // medium is not high
  EXPECT_NEAR(c.near_seen_s, 9 * kPeriod, 1e-9);
  EXPECT_NEAR(c.near_seen_high_s, 0.0, 1e-12);
}

// Where the log says where each beam meets a person (format 6), the arm 0.10 m from the robot counts as
// seen only where a beam meets it near the robot: spot 0 meets it 0.60 m out for cycles 0-9 (not seen),
// 0.20 m out for 10-19 (seen for the close time below 0.25 m, not for the near time below 0.15 m), 0.12 m
// out for 20-29 (seen for both); anywhere along the beam counted all 30 before.
TEST(SafetyOracle, SeenIsJudgedWhereTheBeamMeetsTheRegion) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  Iso15066Oracle anywhere(OracleParams{}, kPeriod);
  for (int i = 0; i < 30; ++i) {
    CycleRecord r = record_at(i);
    set_separation(r, BodyPart::kArm, 0.10);
    r.truth[0] = code(TruthHit::kPersonArm);
    r.level = code(control::DangerLevel::kHigh);
    anywhere.add(r);
    r.truth_separation_m.push_back(i < 10 ? 0.60 : i < 20 ? 0.20 : 0.12);
    r.truth_separation_m.push_back(std::numeric_limits<double>::quiet_NaN());  // spot 1 meets nobody
    oracle.add(r);
  }
  const SafetyCase f = oracle.result();
  ASSERT_TRUE(f.seen_where_beams_meet);
  EXPECT_NEAR(f.coverage.close_s, 30 * kPeriod, 1e-9);
  EXPECT_NEAR(f.coverage.close_seen_s, 19 * kPeriod, 1e-9);  // from cycle 11: two records in a row
  EXPECT_NEAR(f.coverage.near_seen_s, 9 * kPeriod, 1e-9);    // from cycle 21
  EXPECT_NEAR(f.coverage.near_seen_high_s, 9 * kPeriod, 1e-9);
  const SafetyCase g = anywhere.result();
  EXPECT_FALSE(g.seen_where_beams_meet);
  EXPECT_NEAR(g.coverage.close_seen_s, 29 * kPeriod, 1e-9);
  EXPECT_NEAR(g.coverage.near_seen_s, 29 * kPeriod, 1e-9);
}

TEST(SafetyOracle, ProgressAtLowOrMediumAndPresenceLimitedTime) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  double clock = 0.0;
  for (int i = 0; i < 100; ++i) {
    CycleRecord r = record_at(i);
    const bool high = i >= 50 && i < 80;
    r.level = code(high ? control::DangerLevel::kHigh : control::DangerLevel::kLow);
    r.task_time_s = clock;
    if (!high) clock += kPeriod;  // the clock stands while the position task is released
    if (i < 25) r.limit_reasons = control::kLimitPresence | control::kLimitJoints;
    if (i >= 25 && i < 40) r.limit_reasons = control::kLimitJoints;
    oracle.add(r);
  }
  const SafetyCase f = oracle.result();
  EXPECT_NEAR(f.low_medium_s, 70 * kPeriod, 1e-9);
  EXPECT_NEAR(f.task_advance_s, 69 * kPeriod, 1e-9);  // the last record's advance is not in the log
  EXPECT_NEAR(f.presence_limited_s, 25 * kPeriod, 1e-9);
}

TEST(SafetyOracle, ARealLogHasNoTruth) {
  Iso15066Oracle oracle(OracleParams{}, kPeriod);
  for (int i = 0; i < 10; ++i) {
    CycleRecord r = record_at(i);
    r.truth.resize(0);
    r.min_separation_m = std::numeric_limits<double>::quiet_NaN();
    r.sep_region.fill(std::numeric_limits<double>::quiet_NaN());
    r.approach_speed_mps = std::numeric_limits<double>::quiet_NaN();
    oracle.add(r);
  }
  const SafetyCase f = oracle.result();
  EXPECT_FALSE(f.truth);
  EXPECT_FALSE(f.separation);
  EXPECT_EQ(f.ssm_cycles, 0u);
  EXPECT_TRUE(f.contacts.empty());
  EXPECT_NEAR(f.duration_s, 10 * kPeriod, 1e-9);
}

}  // namespace
}  // namespace cellguard::safety
