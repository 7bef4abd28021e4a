#include "tools/placement/plan.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace cellguard::placement {
namespace {

// 100 samples; node 0 detects samples 25-84 (the most of any node), node 1 samples 0-49, node 2 samples
// 50-99, node 3 samples 0-9. Greedy takes node 0 first and needs three nodes for every sample; the smallest
// table that detects all of them is nodes 1 and 2.
DetectionMatrix small_set() {
  DetectionMatrix m(4, 100);
  for (int s = 25; s < 85; ++s) m.set_detection(0, s, 1.0);
  for (int s = 0; s < 50; ++s) m.set_detection(1, s, 1.0);
  for (int s = 50; s < 100; ++s) m.set_detection(2, s, 1.0);
  for (int s = 0; s < 10; ++s) m.set_detection(3, s, 1.0);
  return m;
}

TEST(PlacementPlan, FindsTheKnownSmallestTableBelowTheGreedyOne) {
  const DetectionMatrix m = small_set();
  // 100 of 100 has a lower 95 % bound of 96.4 %, 99 of 100 one of 94.6 %: 0.95 needs every sample.
  const PlanResult plan = plan_smallest(m, m, 0.95, 4, {10.0, 1});
  ASSERT_TRUE(plan.reached);
  EXPECT_EQ(plan.selection.nodes, (std::vector<int>{1, 2}));
  EXPECT_EQ(plan.validation.detected, 100);
  EXPECT_GE(plan.validation.lower95, 0.95);
  // The greedy curve: 60, 85, 100, 100 samples; the exact search tried 2 spots (reached) and 1 (missed).
  ASSERT_EQ(plan.greedy.size(), 4u);
  EXPECT_EQ(plan.greedy[0].detected, 60);
  EXPECT_EQ(plan.greedy[1].detected, 85);
  EXPECT_EQ(plan.greedy[2].detected, 100);
  ASSERT_EQ(plan.refined.size(), 2u);
  EXPECT_EQ(plan.refined[0].spots, 2);
  EXPECT_EQ(plan.refined[1].spots, 1);
  EXPECT_LT(plan.refined[1].lower95, 0.95);
}

TEST(PlacementPlan, ALowerTargetNeedsFewerSpots) {
  const DetectionMatrix m = small_set();
  // 60 of 100: lower bound 49.7 %; 0.45 is reached by node 0 alone.
  const PlanResult plan = plan_smallest(m, m, 0.45, 4, {10.0, 1});
  ASSERT_TRUE(plan.reached);
  EXPECT_EQ(plan.selection.nodes, (std::vector<int>{0}));
}

TEST(PlacementPlan, AnUnreachableTargetGivesTheBestTableOfTheLimit) {
  const DetectionMatrix m = small_set();
  // No 100 samples have a lower bound of 99 %; the best two nodes detect every sample.
  const PlanResult plan = plan_smallest(m, m, 0.99, 2, {10.0, 1});
  EXPECT_FALSE(plan.reached);
  EXPECT_EQ(plan.selection.nodes, (std::vector<int>{1, 2}));
  EXPECT_EQ(plan.validation.detected, 100);
  EXPECT_EQ(plan.greedy.size(), 2u);
}

TEST(PlacementPlan, TheTargetIsJudgedOnTheValidationSet) {
  const DetectionMatrix optimisation = small_set();
  // On the validation set node 2 sees nothing: no table of these nodes reaches 0.95 there.
  DetectionMatrix validation(4, 100);
  for (int s = 0; s < 50; ++s) validation.set_detection(1, s, 1.0);
  for (int s = 25; s < 85; ++s) validation.set_detection(0, s, 1.0);
  const PlanResult plan = plan_smallest(optimisation, validation, 0.95, 4, {10.0, 1});
  EXPECT_FALSE(plan.reached);
  EXPECT_LE(plan.validation.detected, 85);
  EXPECT_EQ(plan.greedy.back().detected, 85);
}

}  // namespace
}  // namespace cellguard::placement
