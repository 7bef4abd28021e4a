// sim::RunSummary on hand-built cycle sequences: stops by cause, the longest stop, the task's progress
// against its nominal clock, the detected share of the time close to a person, contact, and the lines
// the summary prints for them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "tools/simulation/run_summary.hpp"

namespace cellguard::sim {
namespace {

using control::DangerLevel;
using control::OverrideReason;
using control::TaskPhase;

constexpr double kPeriod = 0.004;
constexpr double kSumTolerance = 1e-12;  // times are sums of periods, rounded at every step

CycleFigures cycle(DangerLevel level, OverrideReason reason = OverrideReason::kNone) {
  CycleFigures c;
  c.period_s = kPeriod;
  c.level = level;
  c.override_reason = reason;
  if (level == DangerLevel::kStop) c.phase = TaskPhase::kStopped;
  return c;
}

CycleFigures stop(OverrideReason reason) { return cycle(DangerLevel::kStop, reason); }

void add(RunSummary& summary, const CycleFigures& c, int times) {
  for (int i = 0; i < times; ++i) summary.add(c);
}

std::string printed(const RunSummary& summary) {
  std::ostringstream out;
  summary.print(out);
  return out.str();
}

TEST(RunSummaryStops, CountsOnsetsByTheCauseOfTheirFirstCycle) {
  RunSummary s;
  add(s, cycle(DangerLevel::kLow), 10);
  add(s, stop(OverrideReason::kMinimumRange), 5);
  add(s, stop(OverrideReason::kSpotFault), 3);  // the same stop, another cause: not a new onset
  add(s, cycle(DangerLevel::kMedium), 4);
  add(s, stop(OverrideReason::kSpotFault), 2);
  add(s, cycle(DangerLevel::kLow), 1);
  add(s, stop(OverrideReason::kMinimumRange), 1);

  EXPECT_EQ(s.stop_onsets(OverrideReason::kMinimumRange), 2u);
  EXPECT_EQ(s.stop_onsets(OverrideReason::kSpotFault), 1u);
  EXPECT_EQ(s.stop_onsets(OverrideReason::kSensorStale), 0u);
  EXPECT_EQ(s.stop_onsets(OverrideReason::kNone), 0u);
  EXPECT_EQ(s.stop_onsets(), 3u);
  EXPECT_NEAR(s.longest_stop_s(), 8 * kPeriod, kSumTolerance);
}

TEST(RunSummaryStops, AStopAtTheFirstCycleIsAnOnset) {
  RunSummary s;
  add(s, stop(OverrideReason::kRobotStale), 3);
  EXPECT_EQ(s.stop_onsets(OverrideReason::kRobotStale), 1u);
  EXPECT_EQ(s.stop_onsets(), 1u);
  EXPECT_NEAR(s.longest_stop_s(), 3 * kPeriod, kSumTolerance);
}

TEST(RunSummaryStops, TheLongestStopIsTheLongestUninterruptedRunNotTheSum) {
  RunSummary s;
  add(s, stop(OverrideReason::kSensorStale), 4);
  add(s, cycle(DangerLevel::kHigh), 1);
  add(s, stop(OverrideReason::kSensorStale), 6);
  add(s, cycle(DangerLevel::kLow), 1);
  add(s, stop(OverrideReason::kSensorStale), 5);
  EXPECT_EQ(s.stop_onsets(OverrideReason::kSensorStale), 3u);
  EXPECT_NEAR(s.longest_stop_s(), 6 * kPeriod, kSumTolerance);

  // A stop's duration sums the cycles' own periods (a log's cycles are not all one period).
  CycleFigures longer = stop(OverrideReason::kDeadlineOverrun);
  longer.period_s = 0.01;
  s.add(cycle(DangerLevel::kLow));
  add(s, longer, 3);
  EXPECT_NEAR(s.longest_stop_s(), 0.03, kSumTolerance);
}

TEST(RunSummaryStops, NoStopsMeansZero) {
  RunSummary s;
  EXPECT_EQ(s.stop_onsets(), 0u);
  EXPECT_EQ(s.longest_stop_s(), 0.0);
  add(s, cycle(DangerLevel::kHigh), 10);
  EXPECT_EQ(s.stop_onsets(), 0u);
  EXPECT_EQ(s.longest_stop_s(), 0.0);
  EXPECT_NE(printed(s).find("  stops by cause: none\n"), std::string::npos) << printed(s);
}

// A run that approaches for 10 cycles, then runs the task for 90 of which 30 are a stop that freezes the
// task clock.
RunSummary hindered_task() {
  RunSummary s;
  double clock = 0.0;
  for (int k = 0; k < 100; ++k) {
    CycleFigures c = cycle(DangerLevel::kLow);
    c.phase = k < 10 ? TaskPhase::kApproach : TaskPhase::kRunning;
    if (k >= 40 && k < 70) {
      c = stop(OverrideReason::kMinimumRange);
    }
    c.task_time_s = clock;
    if (c.phase == TaskPhase::kRunning) clock += kPeriod;  // the controller reports the clock it started with
    s.add(c);
  }
  return s;
}

TEST(RunSummaryTask, ProgressIsTheTaskClockAgainstTheTimeSinceTheTaskFirstRan) {
  const RunSummary s = hindered_task();
  EXPECT_NEAR(s.nominal_task_time_s(), 90 * kPeriod, kSumTolerance);  // the approach does not count
  EXPECT_NEAR(s.task_time_s(), 59 * kPeriod, kSumTolerance);  // 60 running cycles, reported before each step
  EXPECT_NEAR(s.task_progress(), 59.0 / 90.0, 1e-12);
  EXPECT_NE(printed(s).find("  task progress: 0.24 s of 0.36 s nominal (65.6 %)\n"), std::string::npos)
      << printed(s);
}

TEST(RunSummaryTask, ProgressIsUnknownBeforeTheTaskRuns) {
  RunSummary s;
  EXPECT_TRUE(std::isnan(s.task_time_s()));
  EXPECT_TRUE(std::isnan(s.task_progress()));
  for (int k = 0; k < 20; ++k) {
    CycleFigures c = cycle(DangerLevel::kLow);
    c.phase = TaskPhase::kApproach;
    c.task_time_s = 0.0;
    s.add(c);
  }
  EXPECT_EQ(s.task_time_s(), 0.0);
  EXPECT_EQ(s.nominal_task_time_s(), 0.0);
  EXPECT_TRUE(std::isnan(s.task_progress()));
  EXPECT_NE(printed(s).find("  task progress: unknown (the task never ran)\n"), std::string::npos)
      << printed(s);

  // The first running cycle starts the nominal clock, also when it comes after a stop.
  s.add(stop(OverrideReason::kSpotFault));
  EXPECT_EQ(s.nominal_task_time_s(), 0.0);
  CycleFigures running = cycle(DangerLevel::kLow);
  running.task_time_s = 0.0;
  s.add(running);
  EXPECT_NEAR(s.nominal_task_time_s(), kPeriod, kSumTolerance);
  EXPECT_EQ(s.task_progress(), 0.0);
  s.add(stop(OverrideReason::kSpotFault));  // stopped and recovering cycles count as nominal time
  EXPECT_NEAR(s.nominal_task_time_s(), 2 * kPeriod, kSumTolerance);
}

TEST(RunSummaryTask, AnUnknownClockAtTheLastCycleIsUnknownProgress) {
  RunSummary s;
  CycleFigures c = cycle(DangerLevel::kLow);
  c.task_time_s = 1.0;
  s.add(c);
  EXPECT_EQ(s.task_time_s(), 1.0);
  s.add(cycle(DangerLevel::kLow));  // task_time_s defaults to NaN
  EXPECT_TRUE(std::isnan(s.task_time_s()));
  EXPECT_TRUE(std::isnan(s.task_progress()));
  EXPECT_NEAR(s.nominal_task_time_s(), 2 * kPeriod, kSumTolerance);
  EXPECT_NE(printed(s).find("  task progress: unknown (no task clock)\n"), std::string::npos) << printed(s);
}

CycleFigures at(double separation_m, DangerLevel level) {
  CycleFigures c =
      cycle(level, level == DangerLevel::kStop ? OverrideReason::kMinimumRange : OverrideReason::kNone);
  c.min_separation_m = separation_m;
  return c;
}

TEST(RunSummaryClose, NearAndVeryNearTimeAndTheShareDetected) {
  RunSummary s;
  add(s, at(std::numeric_limits<double>::infinity(), DangerLevel::kLow), 10);  // nobody in the cell
  add(s, at(0.40, DangerLevel::kMedium), 5);                                   // detected, not near
  add(s, at(0.25, DangerLevel::kLow), 5);                                      // at the threshold: not near
  add(s, at(0.24, DangerLevel::kLow), 2);                                      // near, missed
  add(s, at(0.20, DangerLevel::kMedium), 3);                                   // near, detected
  add(s, at(0.15, DangerLevel::kHigh), 4);    // near (very near starts below 0.15)
  add(s, at(0.14, DangerLevel::kMedium), 6);  // very near: medium counts for near, not for very near
  add(s, at(0.10, DangerLevel::kHigh), 7);
  add(s, at(0.05, DangerLevel::kStop), 8);

  EXPECT_NEAR(s.near_time_s(), (2 + 3 + 4 + 6 + 7 + 8) * kPeriod, kSumTolerance);
  EXPECT_NEAR(s.near_detected_s(), (3 + 4 + 6 + 7 + 8) * kPeriod, kSumTolerance);
  EXPECT_NEAR(s.very_near_time_s(), (6 + 7 + 8) * kPeriod, kSumTolerance);
  EXPECT_NEAR(s.very_near_detected_s(), (7 + 8) * kPeriod, kSumTolerance);
  EXPECT_FALSE(s.contact());

  const std::string text = printed(s);
  EXPECT_NE(text.find("    near      (< 0.25 m):  93.3 % of 0.12 s at medium or above\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("    very near (< 0.15 m):  71.4 % of 0.08 s at high or stop\n"), std::string::npos)
      << text;
}

TEST(RunSummaryClose, NoCloseApproachAndUnknownSeparation) {
  RunSummary s;
  add(s, at(0.5, DangerLevel::kLow), 10);
  EXPECT_EQ(s.near_time_s(), 0.0);
  EXPECT_EQ(s.very_near_time_s(), 0.0);
  std::string text = printed(s);
  EXPECT_NE(text.find("    near      (< 0.25 m): no close approach\n"), std::string::npos) << text;
  EXPECT_NE(text.find("    very near (< 0.15 m): no close approach\n"), std::string::npos) << text;

  add(s, at(0.2, DangerLevel::kLow), 1);
  text = printed(s);
  EXPECT_NE(text.find("    near      (< 0.25 m):   0.0 % of 0.00 s"), std::string::npos) << text;
  EXPECT_NE(text.find("    very near (< 0.15 m): no close approach\n"), std::string::npos) << text;

  // Real cell: no truth, so neither near time nor "no close approach".
  RunSummary real;
  add(real, cycle(DangerLevel::kHigh), 10);  // min_separation_m defaults to NaN
  EXPECT_EQ(real.near_time_s(), 0.0);
  EXPECT_FALSE(real.contact());
  text = printed(real);
  EXPECT_NE(text.find("  close approach: unknown (no simulator truth)\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("no close approach"), std::string::npos) << text;
}

TEST(RunSummaryClose, ContactIsASeparationOfZeroOrLess) {
  RunSummary s;
  add(s, at(0.01, DangerLevel::kStop), 3);
  EXPECT_FALSE(s.contact());
  s.add(at(0.0, DangerLevel::kStop));
  EXPECT_TRUE(s.contact());
  add(s, at(0.3, DangerLevel::kLow), 3);
  EXPECT_TRUE(s.contact()) << "contact stays reported once it happened";
  EXPECT_NE(printed(s).find("CONTACT"), std::string::npos);
}

TEST(RunSummaryPrint, NamesEachStopCauseWithACountAndTheLongestStop) {
  RunSummary s;
  add(s, stop(OverrideReason::kSpotFault), 250);  // 1 s
  add(s, cycle(DangerLevel::kLow), 10);
  add(s, stop(OverrideReason::kMinimumRange), 25);
  add(s, cycle(DangerLevel::kLow), 10);
  add(s, stop(OverrideReason::kMinimumRange), 25);
  const std::string text = printed(s);
  EXPECT_NE(text.find("  stops by cause: spot_fault 1, minimum_range 2; longest 1.00 s\n"), std::string::npos)
      << text;
  EXPECT_EQ(text.find("sensor_stale"), std::string::npos) << text;  // causes without a stop are left out
}

}  // namespace
}  // namespace cellguard::sim
