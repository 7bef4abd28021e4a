// The paper's Table I on the three scenarios of its experiments, in closed loop against the simulated cell:
// low danger keeps both tasks, medium danger releases the orientation only, high danger releases both,
// the tasks come back in reverse order through the recovery phase, the robot's limits hold throughout and
// nobody is touched.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/simulation/scenario_run.hpp"

namespace cellguard::test {
namespace {

using control::DangerLevel;
using control::TaskPhase;

class TableOne : public ::testing::TestWithParam<const char*> {
 protected:
  const ScenarioRun& run() const { return run_scenario(GetParam()); }
};

// Cycles past the approach to the task's first pose.
bool settled(const CycleRow& row) { return row.phase != TaskPhase::kApproach; }

TEST_P(TableOne, VisitsAllThreeDangerLevels) {
  int seen[4] = {0, 0, 0, 0};
  for (const CycleRow& row : run().rows) ++seen[static_cast<int>(row.level)];
  EXPECT_GT(seen[static_cast<int>(DangerLevel::kLow)], 0);
  EXPECT_GT(seen[static_cast<int>(DangerLevel::kMedium)], 0);
  EXPECT_GT(seen[static_cast<int>(DangerLevel::kHigh)], 0);
}

TEST_P(TableOne, NoPersonRobotContact) {
  double smallest = INFINITY;
  for (const CycleRow& row : run().rows) smallest = std::min(smallest, row.min_sep);
  EXPECT_GT(smallest, 0.0) << "a person touched the robot";
}

TEST_P(TableOne, LowDangerKeepsBothTasks) {
  // In low danger nothing takes the tasks away: an error left by an earlier release only shrinks (the CLIK
  // works it off at K_H = 1/s, K_L = 10/s), and after a second both errors are near zero. The presence
  // limit slows the return as it slows every motion near a person: the second is lengthened by the time
  // the limit slowed the stretch, to 2 s at most.
  const auto& rows = run().rows;
  double low_since = -1.0;
  double e_pos_at_entry = 0.0;
  double e_ori_at_entry = 0.0;
  int settled_checks = 0;
  double slowed_s = 0.0;  // time of this stretch under the presence limit
  const double period = run().config->params.period_s;
  for (const CycleRow& row : rows) {
    const bool low_running = row.level == DangerLevel::kLow && row.phase == TaskPhase::kRunning;
    if (!low_running) {
      low_since = -1.0;
      continue;
    }
    if (low_since < 0.0) {
      low_since = row.t;
      slowed_s = 0.0;
      e_pos_at_entry = row.e_pos;
      e_ori_at_entry = row.e_ori;
    }
    // Tracking a moving path leaves a small lag (the paper's Fig. 13 shows it for the orientation).
    ASSERT_LE(row.e_pos, std::max(e_pos_at_entry, 1e-3)) << "t = " << row.t;
    ASSERT_LE(row.e_ori, std::max(e_ori_at_entry, 1e-2)) << "t = " << row.t;
    if (row.limit_reasons & control::kLimitPresence) slowed_s += period;
    if (row.t - low_since < std::min(2.0, 1.0 + slowed_s)) continue;
    ++settled_checks;
    ASSERT_LT(row.e_pos, 1e-3) << "t = " << row.t;
    ASSERT_LT(row.e_ori, 1e-2) << "t = " << row.t;
  }
  EXPECT_GT(settled_checks, 0) << "no stretch of 1 s in low danger";
}

TEST_P(TableOne, MediumDangerReleasesOrientationOnly) {
  // The position task is kept (error below 5 mm) while the orientation is given up to the evasion.
  double largest_e_pos = 0.0;
  double largest_e_ori = 0.0;
  for (const CycleRow& row : run().rows) {
    if (row.level != DangerLevel::kMedium || row.phase != TaskPhase::kRunning) continue;
    largest_e_pos = std::max(largest_e_pos, row.e_pos);
    largest_e_ori = std::max(largest_e_ori, row.e_ori);
  }
  EXPECT_LT(largest_e_pos, 5e-3);
  EXPECT_GT(largest_e_ori, 1e-3) << "the orientation never gave way to the evasion";
}

TEST_P(TableOne, HighDangerReleasesBothTasks) {
  double largest_e_pos = 0.0;
  double largest_e_ori = 0.0;
  for (const CycleRow& row : run().rows) {
    if (row.level != DangerLevel::kHigh) continue;
    largest_e_pos = std::max(largest_e_pos, row.e_pos);
    largest_e_ori = std::max(largest_e_ori, row.e_ori);
  }
  EXPECT_GT(largest_e_pos, 5e-3) << "the position task was never given up";
  EXPECT_GT(largest_e_ori, 1e-3);
}

TEST_P(TableOne, TasksResumeInReverseOrder) {
  // The position task (m) is released after the orientation (f) and comes back before it: f > 0 only while
  // m = 1, so at every release the orientation has gone first, and at every resumption the position task
  // is back no later than the orientation.
  const auto& rows = run().rows;
  int releases = 0;
  bool released = false;
  for (const CycleRow& row : rows) {
    if (row.level == DangerLevel::kStop) continue;
    if (row.m < 1.0) {
      ASSERT_EQ(row.f, 0.0) << "orientation kept while the position task is released, t = " << row.t;
    }
    if (row.m < 1.0 && !released) {
      released = true;
      ++releases;
    }
    if (released && row.f > 0.0) {
      ASSERT_EQ(row.m, 1.0) << "t = " << row.t;
      released = false;
    }
  }
  EXPECT_GT(releases, 0);
}

TEST_P(TableOne, RecoveryBringsTheErrorsBackToZero) {
  // Every recovery ends back on the suspended reference, and the task restarts from there.
  const auto& rows = run().rows;
  int recoveries = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i - 1].phase == TaskPhase::kRecovering && rows[i].phase == TaskPhase::kRunning) {
      ++recoveries;
      EXPECT_LT(rows[i].e_pos, 2e-3) << "t = " << rows[i].t;
    }
  }
  EXPECT_GT(recoveries, 0);
}

TEST_P(TableOne, ReferencesStayWithinTheRobotLimits) {
  const ScenarioRun& r = run();
  const control::ControllerParams& params = r.config->params;
  const double period = params.period_s;
  const auto& joints = r.config->cell.robot.joints;
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const CycleRow& row = r.rows[i];
    for (int j = 0; j < control::kNumJoints; ++j) {
      const auto& joint = joints[static_cast<std::size_t>(j)];
      ASSERT_GE(row.q_ref[j], joint.lower) << "joint " << j + 1 << " t = " << row.t;
      ASSERT_LE(row.q_ref[j], joint.upper) << "joint " << j + 1 << " t = " << row.t;
      ASSERT_LE(std::abs(row.qd_ref[j]), joint.max_velocity * (1.0 + 1e-9)) << "joint " << j + 1;
      if (i > 0) {
        const double accel = (row.qd_ref[j] - r.rows[i - 1].qd_ref[j]) / period;
        ASSERT_LE(std::abs(accel), params.max_acceleration[j] * (1.0 + 1e-6))
            << "joint " << j + 1 << " t = " << row.t;
      }
    }
  }
}

TEST_P(TableOne, ReachesTheTask) {
  // The approach from the start-up pose ends, and the run spends most of its time on the task.
  const auto& rows = run().rows;
  const auto on_task = std::count_if(rows.begin(), rows.end(), settled);
  EXPECT_GT(on_task, static_cast<long>(rows.size() / 2));
}

INSTANTIATE_TEST_SUITE_P(Scenarios, TableOne,
                         ::testing::Values("fixed-pose", "linear-path", "pick-and-place"),
                         [](const auto& param_info) {
                           std::string name = param_info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace cellguard::test
