// The three ORCA samples: signatures as the interface defines them, and round trips through the codec.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <span>

#include "drivers/labcomm/labcomm.hpp"
#include "drivers/orca/daemon_codec.hpp"
#include "drivers/orca/samples.hpp"

namespace cellguard::orca::test {
namespace {

namespace lc = cellguard::labcomm;

TEST(OrcaSamples, SignaturesMatchTheInterface) {
  EXPECT_EQ(lc::signature_to_text(lc::signature_of<RobotState>(), "robot_state"),
            "struct { int session_id; int seq; long t_ctrl_us; int ack_cmd_seq; int status; int late_count; "
            "int miss_count; double q[6]; double qd[6]; double tau[6]; double q_ref_ctrl[6]; } robot_state");
  EXPECT_EQ(lc::signature_to_text(lc::signature_of<JointCommand>(), "joint_command"),
            "struct { int session_id; int seq; int echo_state_seq; long t_pc_us; int mode; double q_ref[6]; "
            "double qd_ref[6]; double tau_ff[6]; double speed_scale; int flags; } joint_command");
  EXPECT_EQ(lc::signature_to_text(lc::signature_of<Session>(), "session"),
            "struct { int kind; int session_id; int protocol_version; int period_us; int n_joints; "
            "string text; } session");
}

TEST(OrcaSamples, FixedWireSizes) {
  // 7 ints/longs (4*6 + 8) and 24 doubles.
  EXPECT_EQ(lc::encoded_size(RobotState{}), 6 * 4 + 8 + 24 * 8);
  EXPECT_EQ(lc::encoded_size(JointCommand{}), 5 * 4 + 8 + 19 * 8);
}

TEST(OrcaSamples, ConstantsHaveTheirWireValues) {
  EXPECT_EQ(status_mask(StatusBit::motors_on), 1);
  EXPECT_EQ(status_mask(StatusBit::external_control_active), 2);
  EXPECT_EQ(status_mask(StatusBit::emergency_stop), 4);
  EXPECT_EQ(status_mask(StatusBit::servo_fault), 8);
  EXPECT_EQ(status_mask(StatusBit::in_hold), 16);
  EXPECT_EQ(static_cast<int>(CommandMode::position_velocity_torque), 3);
  EXPECT_EQ(static_cast<int>(SessionKind::hello), 1);
  EXPECT_EQ(static_cast<int>(SessionKind::bye), 4);
}

template <class T>
T round_trip(const T& value) {
  lc::Encoder encoder;
  const auto tx = encoder.add<T>();
  lc::Decoder decoder;
  const auto rx_sample = decoder.add<T>();
  std::array<std::uint8_t, lc::max_packet_size<T>()> buffer{};
  lc::Received rx;
  auto send = [&](lc::EncodeResult r) {
    EXPECT_TRUE(r.ok());
    return decoder.read_datagram(std::span(buffer).first(r.size), rx);
  };
  EXPECT_EQ(send(encoder.write_version(buffer)), lc::Error::ok);
  EXPECT_EQ(send(encoder.write_sample_def(tx, buffer)), lc::Error::ok);
  EXPECT_EQ(send(encoder.write(tx, value, buffer)), lc::Error::ok);
  T out{};
  EXPECT_EQ(decoder.decode(rx, rx_sample, out), lc::Error::ok);
  return out;
}

TEST(OrcaSamples, RobotStateRoundTrip) {
  RobotState s;
  s.session_id = -7;
  s.seq = std::numeric_limits<std::int32_t>::max();
  s.t_ctrl_us = 1'234'567'890'123;
  s.ack_cmd_seq = std::numeric_limits<std::int32_t>::min();
  s.status = 0x1f;
  s.late_count = 3;
  s.miss_count = 4;
  for (std::size_t i = 0; i < kJoints; ++i) {
    s.q[i] = 0.1 * static_cast<double>(i) - 0.25;
    s.qd[i] = -1.5 * static_cast<double>(i);
    s.tau[i] = 10.0 + static_cast<double>(i);
    s.q_ref_ctrl[i] = 1e-9 * static_cast<double>(i);
  }
  EXPECT_EQ(round_trip(s), s);
}

TEST(OrcaSamples, JointCommandRoundTrip) {
  JointCommand c;
  c.session_id = 42;
  c.seq = 9;
  c.echo_state_seq = 8;
  c.t_pc_us = -1;
  c.mode = static_cast<std::int32_t>(CommandMode::position_velocity);
  c.q_ref = {1, 2, 3, 4, 5, 6};
  c.qd_ref = {-1, -2, -3, -4, -5, -6};
  c.tau_ff = {0.5, 0, 0, 0, 0, -0.5};
  c.speed_scale = 0.75;
  c.flags = 0x55;
  EXPECT_EQ(round_trip(c), c);
}

TEST(OrcaSamples, SessionRoundTrip) {
  Session s;
  s.kind = static_cast<std::int32_t>(SessionKind::reject);
  s.session_id = 77;
  s.protocol_version = kProtocolVersion;
  s.period_us = kDefaultPeriodUs;
  s.n_joints = 6;
  ASSERT_TRUE(s.text.assign("wrong period_us"));
  EXPECT_EQ(round_trip(s), s);
}

TEST(OrcaSamples, DaemonCodecFeedsTheLink) {
  LinkConfig config;
  config.controller_address = 0x7f000001;
  config.max_joint_speed.fill(1.0);
  SessionRules link(config);
  DaemonCodec codec;
  const Endpoint controller{0x7f000001, 5000};

  // The controller's encoder: robot_state and session.
  lc::Encoder peer;
  const auto tx_state = peer.add<RobotState>();
  const auto tx_session = peer.add<Session>();
  std::array<std::uint8_t, DaemonCodec::kMaxDatagram> buffer{};
  Session reply;
  auto deliver = [&](lc::EncodeResult r, Endpoint from = Endpoint{0x7f000001, 5000}) {
    EXPECT_TRUE(r.ok());
    return codec.receive(std::span(buffer).first(r.size), from, 10'000, link, reply);
  };
  EXPECT_EQ(deliver(peer.write_version(buffer)), RxVerdict::definitions);
  EXPECT_EQ(deliver(peer.write_sample_def(tx_state, buffer)), RxVerdict::definitions);
  EXPECT_EQ(deliver(peer.write_sample_def(tx_session, buffer)), RxVerdict::definitions);
  Session hello;
  hello.kind = static_cast<std::int32_t>(SessionKind::hello);
  hello.session_id = 5;
  hello.protocol_version = kProtocolVersion;
  hello.period_us = kDefaultPeriodUs;
  hello.n_joints = 6;
  EXPECT_EQ(deliver(peer.write(tx_session, hello, buffer)), RxVerdict::session_accepted);
  EXPECT_EQ(link.reply_to(), controller);
  RobotState state;
  state.session_id = 5;
  EXPECT_EQ(deliver(peer.write(tx_state, state, buffer)), RxVerdict::state_accepted);
  EXPECT_EQ(deliver(peer.write(tx_state, state, buffer), Endpoint{0x7f000002, 5000}),
            RxVerdict::dropped_wrong_source);
  const lc::EncodeResult truncated = peer.write(tx_state, state, buffer);
  EXPECT_EQ(codec.receive(std::span(buffer).first(truncated.size - 1), controller, 10'000, link, reply),
            RxVerdict::dropped_malformed);
  EXPECT_EQ(codec.last_error(), lc::Error::truncated);

  // The daemon's packets decode on the controller side.
  lc::Decoder controller_rx;
  const auto rx_command = controller_rx.add<JointCommand>();
  lc::Received rx;
  auto to_controller = [&](lc::EncodeResult r) {
    EXPECT_TRUE(r.ok());
    return controller_rx.read_datagram(std::span(buffer).first(r.size), rx);
  };
  EXPECT_EQ(to_controller(codec.write_version(buffer)), lc::Error::ok);
  for (std::size_t i = 0; i < DaemonCodec::definition_count(); ++i) {
    EXPECT_EQ(to_controller(codec.write_sample_def(i, buffer)), lc::Error::ok);
  }
  JointCommand command;
  EXPECT_EQ(link.make_command({}, 10'100, command), CommandOutcome::hold);
  EXPECT_EQ(to_controller(codec.write(command, buffer)), lc::Error::ok);
  JointCommand decoded;
  EXPECT_EQ(controller_rx.decode(rx, rx_command, decoded), lc::Error::ok);
  EXPECT_EQ(decoded, command);
}

}  // namespace
}  // namespace cellguard::orca::test
