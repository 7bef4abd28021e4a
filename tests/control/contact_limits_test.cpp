// ISO/TS 15066 Annex A figures against values computed by hand from the table in docs/safety-case.md.
#include "control/contact_limits.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace cellguard::control {
namespace {

constexpr double kIrb140EffectiveMass = 98.0 / 2.0 + 6.0;  // 55 kg

TEST(ContactLimits, RobotEffectiveMassIsHalfTheMovingMassPlusThePayload) {
  EXPECT_DOUBLE_EQ(robot_effective_mass(98.0, 6.0), 55.0);
  EXPECT_DOUBLE_EQ(robot_effective_mass(20.0, 0.0), 10.0);
}

TEST(ContactLimits, ReducedMassOfTwoMasses) {
  EXPECT_DOUBLE_EQ(reduced_mass(2.0, 2.0), 1.0);
  EXPECT_NEAR(reduced_mass(40.0, 55.0), 40.0 * 55.0 / 95.0, 1e-12);
}

// By hand: v = 2 F / sqrt(mu k), mu = m_H m_R / (m_H + m_R).
TEST(ContactLimits, TransientSpeedOfEveryAdmissibleRegionAgainstTheHandComputedValue) {
  struct Case {
    BodyRegion region;
    double expected_mps;
  };
  // 2F [N], k [N/m], m_H [kg] with m_R = 55 kg:
  const Case cases[] = {
      {BodyRegion::kNeck, 300.0 / std::sqrt((1.2 * 55.0 / 56.2) * 50e3)},
      {BodyRegion::kBackShoulders, 420.0 / std::sqrt((40.0 * 55.0 / 95.0) * 35e3)},
      {BodyRegion::kChest, 280.0 / std::sqrt((40.0 * 55.0 / 95.0) * 25e3)},
      {BodyRegion::kAbdomen, 220.0 / std::sqrt((40.0 * 55.0 / 95.0) * 10e3)},
      {BodyRegion::kPelvis, 360.0 / std::sqrt((40.0 * 55.0 / 95.0) * 25e3)},
      {BodyRegion::kUpperArmElbow, 300.0 / std::sqrt((3.0 * 55.0 / 58.0) * 30e3)},
      {BodyRegion::kLowerArmWrist, 320.0 / std::sqrt((2.0 * 55.0 / 57.0) * 40e3)},
      {BodyRegion::kHandFingers, 280.0 / std::sqrt((0.6 * 55.0 / 55.6) * 75e3)},
      {BodyRegion::kThighsKnees, 440.0 / std::sqrt((75.0 * 55.0 / 130.0) * 50e3)},
      {BodyRegion::kLowerLegs, 260.0 / std::sqrt((75.0 * 55.0 / 130.0) * 60e3)},
  };
  for (const Case& c : cases) {
    EXPECT_NEAR(transient_speed_limit(c.region, kIrb140EffectiveMass), c.expected_mps, 1e-12)
        << to_string(c.region);
  }
  // Rounded figures of docs/safety-case.md: the chest at 0.37 m/s, the lower legs at 0.19 m/s.
  EXPECT_NEAR(transient_speed_limit(BodyRegion::kChest, kIrb140EffectiveMass), 0.368, 0.001);
  EXPECT_NEAR(transient_speed_limit(BodyRegion::kLowerLegs, kIrb140EffectiveMass), 0.188, 0.001);
}

TEST(ContactLimits, NoTransientContactWithTheHeadIsAdmissible) {
  EXPECT_EQ(transient_speed_limit(BodyRegion::kSkullForehead, kIrb140EffectiveMass), 0.0);
  EXPECT_EQ(transient_speed_limit(BodyRegion::kFace, kIrb140EffectiveMass), 0.0);
  // The quasi-static bound still gives a speed: the face's 65 N against mu = 4.4*55/59.4, k = 75 N/mm.
  EXPECT_NEAR(quasi_static_speed_limit(BodyRegion::kFace, kIrb140EffectiveMass),
              65.0 / std::sqrt((4.4 * 55.0 / 59.4) * 75e3), 1e-12);
}

TEST(ContactLimits, ALighterRobotMayMoveFasterAgainstTheTrunkButHardlyAgainstTheHand) {
  const double heavy_chest = transient_speed_limit(BodyRegion::kChest, 55.0);
  const double light_chest = transient_speed_limit(BodyRegion::kChest, 10.0);
  const double heavy_hand = transient_speed_limit(BodyRegion::kHandFingers, 55.0);
  const double light_hand = transient_speed_limit(BodyRegion::kHandFingers, 10.0);
  EXPECT_GT(light_chest / heavy_chest, 1.5);
  EXPECT_LT(light_hand / heavy_hand, 1.05);
}

bool has(std::uint32_t set, BodyRegion region) { return (set >> static_cast<unsigned>(region)) & 1u; }

TEST(ContactLimits, RegionsAtHeightFollowTheStatureRange) {
  // Ankle height: the lower legs and the arms (a bending person's hand), no trunk, no head.
  const std::uint32_t ankle = regions_at_height(0.10, 0.0, 1.50, 1.95);
  EXPECT_TRUE(has(ankle, BodyRegion::kLowerLegs));
  EXPECT_TRUE(has(ankle, BodyRegion::kHandFingers));
  EXPECT_FALSE(has(ankle, BodyRegion::kChest));
  EXPECT_FALSE(has(ankle, BodyRegion::kFace));
  // 1.4 m: a head of a 1.50 m person (0.85 * 1.50 = 1.275 m up), a chest of a 1.95 m one; no legs.
  const std::uint32_t high = regions_at_height(1.40, 0.0, 1.50, 1.95);
  EXPECT_TRUE(has(high, BodyRegion::kFace));
  EXPECT_TRUE(has(high, BodyRegion::kChest));
  EXPECT_FALSE(has(high, BodyRegion::kLowerLegs));
  EXPECT_FALSE(has(high, BodyRegion::kThighsKnees));
  // Only tall people: at 1.4 m a 1.60-1.65 m person has no chest (0.83 * 1.65 = 1.37 m) but a head.
  const std::uint32_t short_people = regions_at_height(1.40, 0.0, 1.60, 1.65);
  EXPECT_FALSE(has(short_people, BodyRegion::kChest));
  EXPECT_TRUE(has(short_people, BodyRegion::kSkullForehead));
  // A capsule's thickness widens what it can meet: 0.6 m with 0.05 m either side meets the lower legs of
  // a tall person (0.30 * 1.95 = 0.585 m), 0.6 m alone does not.
  EXPECT_FALSE(has(regions_at_height(0.60, 0.0, 1.50, 1.95), BodyRegion::kLowerLegs));
  EXPECT_TRUE(has(regions_at_height(0.60, 0.05, 1.50, 1.95), BodyRegion::kLowerLegs));
}

}  // namespace
}  // namespace cellguard::control
