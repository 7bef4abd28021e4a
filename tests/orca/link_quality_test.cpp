// Link quality: window, round trip statistics, grades.

#include <gtest/gtest.h>

#include "link_harness.hpp"

namespace cellguard::orca::test {
namespace {

TEST(OrcaQuality, CleanLinkIsExcellent) {
  LinkHarness h;
  h.hello();
  h.cycles(150);
  const QualityReport q = h.link.quality();
  EXPECT_EQ(q.cycles, 100);
  EXPECT_EQ(q.successes, 100);
  EXPECT_DOUBLE_EQ(q.success_rate, 1.0);
  // Each command (sent kComputeUs after its state) is acknowledged by the next state.
  EXPECT_EQ(q.rtt_samples, 100);
  EXPECT_EQ(q.rtt_min_us, kPeriodUs - kComputeUs);
  EXPECT_EQ(q.rtt_max_us, kPeriodUs - kComputeUs);
  EXPECT_EQ(q.rtt_mean_us, kPeriodUs - kComputeUs);
  EXPECT_EQ(q.grade, LinkGrade::excellent);
}

TEST(OrcaQuality, PartWindowIsPoor) {
  LinkHarness h;
  h.hello();
  h.cycles(50);
  EXPECT_EQ(h.link.quality().grade, LinkGrade::poor);
}

TEST(OrcaQuality, GradesFollowTheSuccessRate) {
  struct Case {
    int missing;  // of 100 cycles
    LinkGrade grade;
  };
  for (const Case c : {Case{0, LinkGrade::excellent}, Case{1, LinkGrade::excellent}, Case{3, LinkGrade::good},
                       Case{5, LinkGrade::good}, Case{10, LinkGrade::fair}, Case{20, LinkGrade::fair},
                       Case{25, LinkGrade::poor}}) {
    LinkHarness h;
    h.hello();
    for (int i = 0; i < 100; ++i) {
      // Spread the gaps so none reaches the timeout.
      if (i % 4 == 1 && (i / 4) < c.missing) {
        h.silent_cycle();
      } else {
        h.cycle();
      }
    }
    EXPECT_EQ(h.link.quality().successes, 100 - c.missing);
    EXPECT_EQ(h.link.quality().grade, c.grade) << c.missing << " missing";
  }
}

TEST(OrcaQuality, SlowRoundTripLowersTheGrade) {
  LinkHarness h;
  h.hello();
  h.cycles(100);
  // The controller acknowledges the command only one state later: round trip of about two periods.
  for (int i = 0; i < 10; ++i) {
    RobotState s = h.next_state();
    s.ack_cmd_seq = h.command.seq - 1;
    h.link.on_robot_state(kController, s, h.now_us);
    h.seq = LinkHarness::seq_after(h.seq);
    h.link.make_command({}, h.now_us + kComputeUs, h.command);
    h.link.tick(h.now_us + kComputeUs);
    h.now_us += kPeriodUs;
  }
  h.cycles(1);
  const QualityReport q = h.link.quality();
  EXPECT_EQ(q.rtt_max_us, 2 * kPeriodUs - kComputeUs);
  EXPECT_EQ(q.rtt_min_us, kPeriodUs - kComputeUs);
  EXPECT_EQ(q.grade, LinkGrade::fair);
}

TEST(OrcaQuality, LateCommandsLowerTheGrade) {
  LinkHarness h;
  h.hello();
  h.cycles(100);
  for (int i = 0; i < 3; ++i) {
    ++h.late_count;
    h.cycle();
  }
  const QualityReport q = h.link.quality();
  EXPECT_EQ(q.late_cycles, 3);
  EXPECT_EQ(q.grade, LinkGrade::fair);
  EXPECT_EQ(h.link.start_commanding(), CommandingOutcome::quality_too_low);
  EXPECT_EQ(to_text(q.grade), "fair");
}

TEST(OrcaQuality, WindowForgetsOldCycles) {
  LinkHarness h;
  h.hello();
  h.cycle();
  for (int i = 0; i < 2; ++i) h.silent_cycle();
  h.cycles(100);
  EXPECT_EQ(h.link.quality().successes, 100);
  EXPECT_EQ(h.link.quality().grade, LinkGrade::excellent);
}

}  // namespace
}  // namespace cellguard::orca::test
