// The link thread's loop over ABB EGM: the same rig as the ORCA tests (tests/daemon/link_rig.hpp), with a
// scripted EGM controller that sends EgmRobot (built with the generated protobuf code) and plays an ideal
// servo on the planned joints of each EgmSensor. The rules are the ORCA link's: bumpless start after the
// grade window, braking on late answers and a named stop, a pinned peer, the hold at shutdown, reset.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include "daemon/runtime/link_loop.hpp"
#include "egm.pb.h"
#include "tests/daemon/link_rig.hpp"

namespace cellguard::runtime {
namespace {

using namespace test;  // NOLINT: the rig of tests/daemon/link_rig.hpp
using orca::LinkFault;
using orca::LinkState;

constexpr double kDeg = std::numbers::pi / 180.0;

LinkLoopConfig egm_loop_config() {
  LinkLoopConfig c = loop_config();
  c.wire.protocol = WireProtocol::egm;
  return c;
}

class EgmScriptedController {
 public:
  udp::Address address() const { return socket_.local_address(); }

  // The next EgmRobot (seqno counts from 0), or one with the given seqno.
  void state(udp::Address to) { state_with_seqno(to, seqno_++); }
  void state_with_seqno(udp::Address to, std::uint32_t seqno) {
    abb::egm::EgmRobot robot;
    robot.mutable_header()->set_seqno(seqno);
    robot.mutable_header()->set_tm(static_cast<std::uint32_t>(now_ns() / 1'000'000));
    robot.mutable_header()->set_mtype(abb::egm::EgmHeader::MSGTYPE_DATA);
    for (const double v : q) robot.mutable_feedback()->mutable_joints()->add_joints(v / kDeg);
    robot.mutable_motorstate()->set_state(abb::egm::EgmMotorState::MOTORS_ON);
    robot.mutable_mcistate()->set_state(abb::egm::EgmMCIState::MCI_RUNNING);
    robot.mutable_rapidexecstate()->set_state(abb::egm::EgmRapidCtrlExecState::RAPID_RUNNING);
    const std::size_t size = robot.ByteSizeLong();
    ASSERT_TRUE(robot.SerializeToArray(buffer_.data(), static_cast<int>(size)));
    (void)socket_.send_to(std::span(buffer_).first(size), to);
  }

  void read_until(std::int64_t deadline_ns = 0) {
    read_datagrams(socket_, rx_, deadline_ns, [this](std::span<const std::uint8_t> bytes) { handle(bytes); });
  }

  std::uint32_t next_seqno() const { return seqno_; }

  // Each EgmSensor in the link's units: q_ref the planned joints, qd_ref the speedRef joints.
  std::vector<ReceivedCommand> commands;
  std::uint64_t unreadable = 0;
  orca::JointVector q{0.0, -0.3, 0.4, 0.0, 0.5, 0.0};

 private:
  void handle(std::span<const std::uint8_t> bytes) {
    abb::egm::EgmSensor sensor;
    if (!sensor.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())) ||
        sensor.planned().joints().joints_size() != 6) {
      ++unreadable;
      return;
    }
    ReceivedCommand c;
    c.t_ns = now_ns();
    c.command.seq = static_cast<std::int32_t>(sensor.header().seqno());
    c.command.mode = static_cast<std::int32_t>(orca::CommandMode::position_velocity);
    for (int i = 0; i < 6; ++i) {
      c.command.q_ref[static_cast<std::size_t>(i)] = sensor.planned().joints().joints(i) * kDeg;
      c.command.qd_ref[static_cast<std::size_t>(i)] =
          sensor.speedref().joints().joints_size() == 6 ? sensor.speedref().joints().joints(i) * kDeg : 0.0;
    }
    q = c.command.q_ref;  // the ideal servo
    commands.push_back(c);
  }

  udp::UdpSocket socket_{udp::Address{udp::kLoopback, 0}};
  std::array<std::uint8_t, 2048> buffer_{};
  std::array<std::uint8_t, 2048> rx_{};
  std::uint32_t seqno_ = 0;
};

RobotSample handed_to_control(LinkRig& rig) {
  handoff::Sample<RobotSample> sample;
  EXPECT_TRUE(rig.robot.try_read(sample));
  return sample.value;
}

TEST(EgmLinkLoop, CommandsBumplesslyAfterTheGradeWindowAndHandsOverEstimatedSpeeds) {
  LinkRig rig(egm_loop_config());
  EgmScriptedController controller;
  const orca::JointVector start = controller.q;
  rig.start_commanding(controller);
  // Until commanding every reply held the measured position at rest; the first commanding reply too.
  ASSERT_GE(controller.commands.size(), 99u);
  for (const ReceivedCommand& c : controller.commands) {
    for (std::size_t i = 0; i < orca::kJoints; ++i) EXPECT_NEAR(c.command.q_ref[i], start[i], 1e-12);
    EXPECT_EQ(c.command.qd_ref, orca::JointVector{});
  }
  const std::size_t first = controller.commands.size();
  for (int i = 0; i < 40; ++i) rig.cycle(controller);
  ASSERT_EQ(controller.commands.size(), first + 40);
  EXPECT_EQ(rig.loop.link().state(), LinkState::commanding);
  expect_smooth(controller.commands, first + 2);
  EXPECT_NEAR(controller.commands.back().command.qd_ref[0], kCommandedSpeed, 1e-9);
  // EgmRobot carries no speeds: the control thread gets them differenced from the positions.
  const RobotSample handed = handed_to_control(rig);
  EXPECT_NEAR(handed.state.qd[0], kCommandedSpeed, 0.01);
  EXPECT_NEAR(handed.state.qd[1], 0.0, 1e-9);
  EXPECT_EQ(rig.link_status().quality.rtt_samples, 0) << "EGM acknowledges nothing: no round trip";
}

TEST(EgmLinkLoop, LateAnswersBrakeFromTheLastReferenceAndThenStopWithANamedFault) {
  LinkRig rig(egm_loop_config());
  EgmScriptedController controller;
  rig.start_commanding(controller);
  for (int i = 0; i < 20; ++i) rig.cycle(controller);
  ASSERT_NEAR(controller.commands.back().command.qd_ref[0], kCommandedSpeed, 1e-9);

  rig.mode = ControlMode::stall;
  const std::size_t stalled_at = controller.commands.size();
  for (int i = 0; i < 30; ++i) rig.cycle(controller);
  const std::vector<ReceivedCommand>& commands = controller.commands;
  ASSERT_EQ(commands.size(), stalled_at + 30) << "every EgmRobot still gets its EgmSensor";
  EXPECT_EQ(rig.loop.link().fault(), LinkFault::answers_late);
  expect_smooth(commands, stalled_at - 1);
  EXPECT_EQ(commands.back().command.qd_ref[0], 0.0);
  EXPECT_EQ(commands[commands.size() - 2].command.q_ref, commands.back().command.q_ref);
  for (std::size_t k = stalled_at; k < commands.size(); ++k) {
    EXPECT_LT(commands[k].command.qd_ref[0], kCommandedSpeed) << "a late answer repeated the moving target";
  }

  // The control thread answers again; the fault holds until `cellguard reset`, which then re-arms.
  rig.mode = ControlMode::answer;
  for (int i = 0; i < 5; ++i) rig.cycle(controller);
  EXPECT_EQ(rig.loop.link().state(), LinkState::fault);
  rig.rearm_requests.fetch_add(1);
  (void)rig.loop.pass(now_ns());
  EXPECT_EQ(rig.link_status().rearm_outcome, orca::RearmOutcome::rearmed);
  for (int i = 0; i < 200 && rig.loop.link().state() != LinkState::commanding; ++i) rig.cycle(controller);
  EXPECT_EQ(rig.loop.link().state(), LinkState::commanding);
}

TEST(EgmLinkLoop, AnotherPortOfTheRobotNeitherRedirectsNorRestartsTheSession) {
  LinkRig rig(egm_loop_config());
  EgmScriptedController controller;
  EgmScriptedController stranger;  // 127.0.0.1 as well, another port
  rig.start_commanding(controller);
  const std::int32_t session = rig.loop.link().session_id();
  const std::size_t before = controller.commands.size();
  EXPECT_TRUE(rig.socket.connected());
  EXPECT_EQ(rig.socket.peer(), controller.address());
  stranger.state_with_seqno(rig.address(), 0);  // "the controller restarted"
  stranger.state_with_seqno(rig.address(), controller.next_seqno() + 1'000'000);
  EXPECT_FALSE(rig.socket.wait_readable_until(now_ns() + 2'000'000)) << "the kernel queued a stranger's";
  for (int i = 0; i < 100; ++i) rig.cycle(controller);
  stranger.read_until(now_ns() + 2'000'000);
  EXPECT_EQ(controller.commands.size() - before, 100u);
  EXPECT_TRUE(stranger.commands.empty());
  EXPECT_EQ(rig.loop.link().session_id(), session);
  EXPECT_EQ(rig.loop.link().state(), LinkState::commanding);
  EXPECT_EQ(rig.loop.link().counters().wrong_source, 0u) << "a stranger's datagram reached the link";
}

// EGM has no bye: a session ends when the controller falls silent. Then the socket reads anyone again, and
// the robot's EgmRobot from a new port start a session of their own, to which the socket is connected.
TEST(EgmLinkLoop, AfterATimeoutANewPortStartsASessionAndTheOldOneIsFilteredOut) {
  LinkRig rig(egm_loop_config());
  EgmScriptedController controller;
  rig.start_commanding(controller);
  const std::int32_t session = rig.loop.link().session_id();
  rig.idle_until(now_ns() + 30'000'000);
  ASSERT_EQ(rig.loop.link().fault(), LinkFault::comm_timeout);
  EXPECT_FALSE(rig.socket.connected());
  EgmScriptedController restarted;
  restarted.q = controller.q;
  for (int i = 0; i < 3; ++i) rig.cycle(restarted);
  EXPECT_EQ(restarted.commands.size(), 3u);
  EXPECT_NE(rig.loop.link().session_id(), session);
  EXPECT_EQ(rig.loop.link().state(), LinkState::monitoring);
  EXPECT_EQ(rig.loop.link().peer().port, restarted.address().port);
  EXPECT_TRUE(rig.socket.connected());
  EXPECT_EQ(rig.socket.peer(), restarted.address());
  controller.state(rig.address());
  EXPECT_FALSE(rig.socket.wait_readable_until(now_ns() + 2'000'000)) << "the old port still reaches the link";
  EXPECT_EQ(rig.loop.peer_filter_failures(), 0u);
}

TEST(EgmLinkLoop, ARestartWithSeqnoZeroIsANewSessionThatStartsAtRest) {
  LinkRig rig(egm_loop_config());
  EgmScriptedController controller;
  rig.start_commanding(controller);
  for (int i = 0; i < 10; ++i) rig.cycle(controller);
  const std::int32_t session = rig.loop.link().session_id();
  controller.state_with_seqno(rig.address(), 0);
  rig.pass_when_readable(now_ns() + 10'000'000);
  controller.read_until(now_ns() + 2'000'000);
  EXPECT_NE(rig.loop.link().session_id(), session);
  EXPECT_EQ(rig.loop.link().state(), LinkState::monitoring);
  EXPECT_EQ(controller.commands.back().command.qd_ref, orca::JointVector{});
  EXPECT_EQ(controller.commands.back().command.q_ref, controller.q);
  EXPECT_EQ(handed_to_control(rig).state.qd, orca::JointVector{});
}

TEST(EgmLinkLoop, ShutdownAnswersTheNextStateWithAHold) {
  LinkRig rig(egm_loop_config());
  EgmScriptedController controller;
  rig.start_commanding(controller);
  for (int i = 0; i < 5; ++i) rig.cycle(controller);
  std::atomic<bool> stop{true};  // run() only shuts down
  std::thread link([&] { rig.loop.run(stop); });
  sleep_until(now_ns() + 1'000'000);
  const orca::JointVector measured = controller.q;
  controller.state(rig.address());
  link.join();
  controller.read_until(now_ns() + 5'000'000);
  ASSERT_FALSE(controller.commands.empty());
  EXPECT_EQ(controller.commands.back().command.q_ref, measured);
  EXPECT_EQ(controller.commands.back().command.qd_ref, orca::JointVector{});
  EXPECT_EQ(controller.unreadable, 0u);
}

}  // namespace
}  // namespace cellguard::runtime
