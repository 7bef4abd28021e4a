#include "control/task_release.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace cellguard::control {
namespace {

TEST(ReleaseFactor, ValuesAtTheBandEdgesAndTheThreshold) {
  const double th = 11.5;
  const double eps = 0.15;
  EXPECT_EQ(release_factor(0.0, th, eps), 1.0);
  EXPECT_EQ(release_factor(th * (1.0 - eps), th, eps), 1.0);
  EXPECT_EQ(release_factor(th * (1.0 + eps), th, eps), 0.0);
  EXPECT_EQ(release_factor(100.0, th, eps), 0.0);
  EXPECT_NEAR(release_factor(th, th, eps), 0.5, 1e-15);
  // Just inside the band the factor has left its plateau, continuously.
  EXPECT_LT(release_factor(th * (1.0 - eps) + 1e-3, th, eps), 1.0);
  EXPECT_GT(release_factor(th * (1.0 - eps) + 1e-3, th, eps), 1.0 - 1e-5);
  EXPECT_GT(release_factor(th * (1.0 + eps) - 1e-3, th, eps), 0.0);
  EXPECT_LT(release_factor(th * (1.0 + eps) - 1e-3, th, eps), 1e-5);
}

TEST(ReleaseFactor, IsContinuousAndNonIncreasing) {
  for (const auto& [th, eps] : {std::pair{11.5, 0.15}, std::pair{7.5, 0.25}}) {
    double previous = release_factor(0.0, th, eps);
    const double step = 1e-4;
    // The largest slope of the half sine is pi / (4 eps th).
    const double max_jump = step * std::acos(-1.0) / (4.0 * eps * th) * 1.0001;
    for (double c = step; c < 2.0 * th; c += step) {
      const double value = release_factor(c, th, eps);
      EXPECT_LE(value, previous);
      EXPECT_LE(previous - value, max_jump) << "at " << c;
      EXPECT_GE(value, 0.0);
      EXPECT_LE(value, 1.0);
      previous = value;
    }
  }
}

TEST(ReleaseFactor, NotANumberReleasesAndZeroEpsilonIsAStep) {
  EXPECT_EQ(release_factor(std::numeric_limits<double>::quiet_NaN(), 11.5, 0.15), 0.0);
  EXPECT_EQ(release_factor(std::numeric_limits<double>::infinity(), 11.5, 0.15), 0.0);
  EXPECT_EQ(release_factor(11.5, 11.5, 0.0), 1.0);
  EXPECT_EQ(release_factor(11.5001, 11.5, 0.0), 0.0);
}

TEST(DangerLevel, TableOneWithTheBandsOnTheDangerousSide) {
  EXPECT_EQ(classify_danger(1.0, 1.0, false), DangerLevel::kLow);
  EXPECT_EQ(classify_danger(1.0, 0.99, false), DangerLevel::kMedium);
  EXPECT_EQ(classify_danger(1.0, 0.0, false), DangerLevel::kMedium);
  EXPECT_EQ(classify_danger(0.99, 0.0, false), DangerLevel::kHigh);
  EXPECT_EQ(classify_danger(0.0, 0.0, false), DangerLevel::kHigh);
  EXPECT_EQ(classify_danger(1.0, 1.0, true), DangerLevel::kStop);
  // With the paper's thresholds the levels follow CDF_n in order.
  const double th = 11.5;
  const double th_f = 7.5;
  DangerLevel previous = DangerLevel::kLow;
  for (double c = 0.0; c < 20.0; c += 0.01) {
    const DangerLevel level =
        classify_danger(release_factor(c, th, 0.15), release_factor(c, th_f, 0.25), false);
    EXPECT_GE(static_cast<int>(level), static_cast<int>(previous));
    previous = level;
  }
  EXPECT_EQ(previous, DangerLevel::kHigh);
}

TEST(DangerLevel, Names) {
  EXPECT_STREQ(to_string(DangerLevel::kMedium), "medium");
  EXPECT_STREQ(to_string(OverrideReason::kMinimumRange), "minimum_range");
  EXPECT_STREQ(to_string(TaskPhase::kRecovering), "recovering");
}

}  // namespace
}  // namespace cellguard::control
