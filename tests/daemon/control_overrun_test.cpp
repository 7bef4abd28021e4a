// The control thread's overrun rule against the deadline the link thread really applies: an answer to a
// state that comes after kAnswerDeadlineNs (1.5 ms) was not used, the link braked on its own, so the cycle
// is an overrun even though it ended within the 4 ms period.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "daemon/config/controller_config.hpp"
#include "daemon/runtime/control_loop.hpp"
#include "tests/daemon/daemon_test_support.hpp"

namespace cellguard::runtime {
namespace {

// Each reading of the clock is `step_ns` later than the one before: the cycle's own work seems to take
// (number of readings) x step.
class SteppingClock final : public rt::MonotonicClock {
 public:
  SteppingClock(std::int64_t start_ns, std::int64_t step_ns) : t_ns_(start_ns), step_ns_(step_ns) {}
  std::int64_t now_ns() noexcept override { return t_ns_ += step_ns_; }
  void sleep_until_ns(std::int64_t deadline_ns) noexcept override { t_ns_ = std::max(t_ns_, deadline_ns); }

 private:
  std::int64_t t_ns_;
  std::int64_t step_ns_;
};

// The control thread's hand-offs and a ControlLoop on `clock`, as the daemon wires them.
struct ControlLoopRig {
  explicit ControlLoopRig(rt::MonotonicClock& clock)
      : loaded(config::load_controller_config(daemon_test::kConfig, daemon_test::kScenario)),
        loop(
            ControlLoopIo{
                .robot = robot,
                .state_ready = state_ready,
                .sensor = sensor,
                .command = command,
                .command_ready = command_ready,
                .config = config,
                .records = records,
                .events = events,
                .status = status,
                .heartbeat = heartbeat,
                .daq_lost = daq_lost,
                .stats = stats,
            },
            clock, 4'000'000) {
    config.publish(loaded);
  }

  // Publishes a fresh state received at `t_ns` and runs one cycle on it.
  void cycle_on(const RobotSample& state, std::int64_t t_ns) {
    robot.publish(state, t_ns);
    state_ready.post();
    loop.cycle();
  }

  handoff::LatestValue<RobotSample> robot;
  rt::WakeSignal state_ready, command_ready;
  handoff::LatestValue<SensorSample> sensor;
  handoff::LatestValue<CommandSample> command;
  handoff::SnapshotExchange<control::ControllerConfig> config;
  const control::ControllerConfig loaded;
  handoff::SpscRing<cyclelog::CycleRecord> records{16};
  handoff::SpscRing<cyclelog::LogEvent> events{16};
  handoff::LatestValue<ControlStatus> status;
  std::atomic<std::uint64_t> heartbeat{0};
  const std::atomic<bool> daq_lost{false};
  handoff::LatestValue<rt::ThreadStats> stats_value;
  rt::ThreadStatsRecorder stats{stats_value, 1};
  ControlLoop loop;
};

class ControlOverrunTest : public ::testing::Test {
 protected:
  // One cycle on a fresh state released at t0, its reading of the clock `step_ns` apart; the overruns the
  // thread's statistics counted.
  std::uint64_t overruns_of_one_cycle(std::int64_t step_ns) {
    constexpr std::int64_t t0 = 1'000'000'000;
    SteppingClock clock(t0, step_ns);
    ControlLoopRig rig(clock);
    RobotSample state;
    state.state.seq = 1;
    state.state.q = q0_;
    state.session_id = 7;
    state.received_ns = t0;
    rig.cycle_on(state, t0);
    handoff::Sample<rt::ThreadStats> s;
    EXPECT_TRUE(rig.stats_value.try_read(s));
    EXPECT_EQ(s.value.cycles, 1u);
    return s.value.overruns;
  }

  orca::JointVector q0_ = daemon_test::start_pose();
};

TEST_F(ControlOverrunTest, AnAnswerAfterTheLinksDeadlineIsAnOverrun) {
  // Four readings 0.5 ms apart: the answer is out 2 ms after the state, within the period but after the
  // link gave up waiting.
  EXPECT_EQ(overruns_of_one_cycle(500'000), 1u);
}

TEST_F(ControlOverrunTest, AnAnswerWithinTheLinksDeadlineIsNot) {
  EXPECT_EQ(overruns_of_one_cycle(300'000), 0u);  // 1.2 ms
}

// After the link braked on its own (a late answer), the next command continues from the reference the link
// sent, not from the control thread's own older one: the robot's reference does not jump back.
TEST_F(ControlOverrunTest, TheNextCommandContinuesFromTheLinksBrakingReference) {
  std::int64_t t = 1'000'000'000;
  SteppingClock clock(t, 100'000);
  ControlLoopRig rig(clock);
  const double max_acceleration = rig.loaded.params.max_acceleration.maxCoeff();
  RobotSample state;
  state.state.q = q0_;
  state.session_id = 7;
  // The first state starts the session at q0 (the controller's own reference is q0 from then on).
  state.state.seq = 1;
  state.received_ns = t;
  rig.cycle_on(state, t);
  EXPECT_EQ(rig.loop.adopted_references(), 0u);

  // The link braked on its own: it sent q0 + 0.02 rad on joint 1, moving at 0.1 rad/s.
  t += 4'000'000;
  state.state.seq = 2;
  state.received_ns = t;
  state.sent_substituted = true;
  state.sent_q_ref = q0_;
  state.sent_q_ref[0] += 0.02;
  state.sent_qd_ref = {0.1, 0.0, 0.0, 0.0, 0.0, 0.0};
  rig.cycle_on(state, t);
  EXPECT_EQ(rig.loop.adopted_references(), 1u);
  handoff::Sample<CommandSample> answer;
  ASSERT_TRUE(rig.command.try_read(answer));
  EXPECT_EQ(answer.value.answers_seq, 2);
  // Within one period's motion of the link's reference (speed, plus what the limiter may add), far from q0.
  const double dt = 0.004;
  EXPECT_NEAR(answer.value.q_ref[0], state.sent_q_ref[0], 0.1 * dt + max_acceleration * dt * dt + 1e-9)
      << "the command jumped back towards the controller's own reference " << q0_[0];
  // Without sensor frames the controller waits and answers hold, which the link answers by braking from
  // what it sent; a moving answer must continue the link's speed within the acceleration limit.
  if (!answer.value.hold) {
    EXPECT_LE(std::abs(answer.value.qd_ref[0] - 0.1), max_acceleration * dt + 1e-9) << "a step in speed";
  }
}

}  // namespace
}  // namespace cellguard::runtime
