// The codec: units at the boundary, states, and every way a datagram can be refused.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

#include "drivers/egm/codec.hpp"
#include "egm_fixtures.hpp"

namespace cellguard::egm::test {
namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr double kDeg = std::numbers::pi / 180.0;

DecodeError decode(EgmCodec& codec, const Bytes& bytes, EgmFeedback& out) {
  return codec.decode_robot(bytes, out);
}

TEST(EgmCodec, DecodesUnitsAndStates) {
  EgmCodec codec;
  abb::egm::EgmRobot robot = make_robot(RobotSpec{.seqno = 77, .tm = 123456});
  for (const double d : {1.0, 2.0, 3.0, 4.0, 5.0, 90.0})
    robot.mutable_planned()->mutable_joints()->add_joints(d);
  auto* pos = robot.mutable_feedback()->mutable_cartesian()->mutable_pos();
  pos->set_x(500.0);
  pos->set_y(-250.0);
  pos->set_z(1000.0);
  robot.set_utilizationrate(42.0);
  robot.set_mciconvergencemet(true);

  EgmFeedback f;
  ASSERT_EQ(decode(codec, to_bytes(robot), f), DecodeError::none);
  EXPECT_EQ(f.seqno, 77U);
  EXPECT_EQ(f.robot.seq, 77);
  EXPECT_EQ(f.tm_ms, 123456U);
  EXPECT_EQ(f.robot.t_ctrl_us, 123456000);
  EXPECT_DOUBLE_EQ(f.robot.q[0], 10.0 * kDeg);
  EXPECT_DOUBLE_EQ(f.robot.q[5], -60.0 * kDeg);
  EXPECT_NEAR(f.robot.q[2], 0.5235987755982988, 1e-15);
  EXPECT_TRUE(f.has_planned);
  EXPECT_NEAR(f.robot.q_ref_ctrl[5], std::numbers::pi / 2.0, 1e-15);
  ASSERT_TRUE(f.has_tcp_position);
  EXPECT_DOUBLE_EQ(f.tcp_position_m[0], 0.5);
  EXPECT_DOUBLE_EQ(f.tcp_position_m[1], -0.25);
  EXPECT_DOUBLE_EQ(f.tcp_position_m[2], 1.0);
  EXPECT_DOUBLE_EQ(f.utilization_rate, 42.0);
  EXPECT_TRUE(f.mci_convergence_met);
  EXPECT_EQ(f.motor, MotorState::on);
  EXPECT_EQ(f.mci, MciState::running);
  EXPECT_EQ(f.rapid, RapidExecState::running);
  EXPECT_TRUE(orca::has_status(f.robot.status, orca::StatusBit::motors_on));
  EXPECT_TRUE(orca::has_status(f.robot.status, orca::StatusBit::external_control_active));
  EXPECT_TRUE(allows_commanding(f));
}

TEST(EgmCodec, WithoutPlannedJointsTheReferenceIsTheMeasurement) {
  EgmCodec codec;
  EgmFeedback f;
  ASSERT_EQ(decode(codec, robot_bytes({}), f), DecodeError::none);
  EXPECT_FALSE(f.has_planned);
  EXPECT_EQ(f.robot.q_ref_ctrl, f.robot.q);
  EXPECT_FALSE(f.has_tcp_position);
}

TEST(EgmCodec, CommandingNeedsMotorsOnMciRunningAndRapidRunningOrUndefined) {
  EgmCodec codec;
  struct Case {
    abb::egm::EgmMotorState::MotorStateType motor;
    abb::egm::EgmMCIState::MCIStateType mci;
    abb::egm::EgmRapidCtrlExecState::RapidCtrlExecStateType rapid;
    bool allowed;
  };
  using M = abb::egm::EgmMotorState;
  using C = abb::egm::EgmMCIState;
  using R = abb::egm::EgmRapidCtrlExecState;
  const Case cases[] = {
      {M::MOTORS_ON, C::MCI_RUNNING, R::RAPID_RUNNING, true},
      {M::MOTORS_ON, C::MCI_RUNNING, R::RAPID_UNDEFINED, true},
      {M::MOTORS_ON, C::MCI_RUNNING, R::RAPID_STOPPED, false},
      {M::MOTORS_OFF, C::MCI_RUNNING, R::RAPID_RUNNING, false},
      {M::MOTORS_UNDEFINED, C::MCI_RUNNING, R::RAPID_RUNNING, false},
      {M::MOTORS_ON, C::MCI_STOPPED, R::RAPID_RUNNING, false},
      {M::MOTORS_ON, C::MCI_ERROR, R::RAPID_RUNNING, false},
      {M::MOTORS_ON, C::MCI_UNDEFINED, R::RAPID_RUNNING, false},
  };
  for (const Case& c : cases) {
    EgmFeedback f;
    ASSERT_EQ(decode(codec, robot_bytes({.motor = c.motor, .mci = c.mci, .rapid = c.rapid}), f),
              DecodeError::none);
    EXPECT_EQ(allows_commanding(f), c.allowed) << c.motor << " " << c.mci << " " << c.rapid;
    EXPECT_EQ(orca::has_status(f.robot.status, orca::StatusBit::external_control_active),
              c.mci == C::MCI_RUNNING && c.rapid != R::RAPID_STOPPED);
  }
}

TEST(EgmCodec, AcceptsPackedJoints) {
  // EgmRobot { header { seqno: 3 } feedBack { joints { joints: [6 doubles], packed } } }, by hand.
  Bytes bytes{0x0A, 0x02, 0x08, 0x03, 0x12, 0x34, 0x0A, 0x32, 0x0A, 0x30};
  for (int i = 0; i < 6; ++i) {
    const double deg = 10.0 * (i + 1);
    std::uint64_t bits = 0;
    std::memcpy(&bits, &deg, sizeof bits);
    for (int b = 0; b < 8; ++b) bytes.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));
  }
  EgmCodec codec;
  EgmFeedback f;
  ASSERT_EQ(decode(codec, bytes, f), DecodeError::none);
  EXPECT_EQ(f.seqno, 3U);
  EXPECT_DOUBLE_EQ(f.robot.q[5], 60.0 * kDeg);
}

TEST(EgmCodec, SkipsUndeclaredTopLevelFields) {
  Bytes bytes = robot_bytes({.seqno = 9});
  // testSignals = 7 and measuredForce = 9 (LEN), contents not declared by the schema.
  bytes.insert(bytes.end(), {0x3A, 0x03, 0x0A, 0x01, 0x00, 0x4A, 0x02, 0x08, 0x01});
  // A field number no schema has (VARINT, 200).
  bytes.insert(bytes.end(), {0xF8, 0x06, 0x05});
  EgmCodec codec;
  EgmFeedback f;
  ASSERT_EQ(decode(codec, bytes, f), DecodeError::none);
  EXPECT_EQ(f.seqno, 9U);
}

TEST(EgmCodec, RejectsTruncatedDatagrams) {
  const Bytes full = robot_bytes({});
  // Layout: header, feedBack, then three 4-byte state sub-messages. Any cut before the end of the joints
  // breaks the framing or loses the header or joints.
  const std::size_t joints_end = full.size() - 12;
  EgmCodec codec;
  for (std::size_t n = 1; n < joints_end; ++n) {
    EgmFeedback f;
    const Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_NE(decode(codec, cut, f), DecodeError::none) << "cut at " << n;
  }
  // Inside a state sub-message the framing is broken; at a field boundary the message is valid but
  // incomplete (the missing state reads UNDEFINED, which forbids commanding).
  EgmFeedback f;
  EXPECT_EQ(decode(codec, Bytes(full.begin(), full.end() - 2), f), DecodeError::unparseable);
  ASSERT_EQ(decode(codec, Bytes(full.begin(), full.end() - 8), f), DecodeError::none);  // no MCI state
  EXPECT_FALSE(allows_commanding(f));
}

TEST(EgmCodec, RejectsGarbageAndEmpty) {
  EgmCodec codec;
  EgmFeedback f;
  EXPECT_EQ(decode(codec, Bytes{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}, f),
            DecodeError::unparseable);
  EXPECT_EQ(decode(codec, Bytes{0x0A, 0x7F, 0x08}, f), DecodeError::unparseable);  // length past the end
  EXPECT_EQ(decode(codec, Bytes{0x0C}, f), DecodeError::unparseable);              // end-group, no start
  EXPECT_EQ(decode(codec, Bytes{0x00, 0x01}, f), DecodeError::unparseable);        // field number 0
  EXPECT_EQ(decode(codec, Bytes{}, f), DecodeError::missing_header);
  EXPECT_EQ(decode(codec, Bytes(EgmCodec::kMaxDatagram + 1, 0x08), f), DecodeError::too_large);
  // Bytes that frame correctly but put the wrong wire type on a declared field (header as I64, and
  // utilizationRate as VARINT).
  EXPECT_EQ(decode(codec, Bytes{0x09, 1, 2, 3, 4, 5, 6, 7, 8}, f), DecodeError::unparseable);
  EXPECT_EQ(decode(codec, Bytes{0x50, 0x01}, f), DecodeError::unparseable);
}

TEST(EgmCodec, RejectsMissingParts) {
  EgmCodec codec;
  EgmFeedback f;
  EXPECT_EQ(decode(codec, robot_bytes({.with_header = false}), f), DecodeError::missing_header);
  abb::egm::EgmRobot no_seqno = make_robot({});
  no_seqno.mutable_header()->clear_seqno();
  EXPECT_EQ(decode(codec, to_bytes(no_seqno), f), DecodeError::missing_header);
  EXPECT_EQ(decode(codec, robot_bytes({.with_feedback = false}), f), DecodeError::missing_joints);
  EXPECT_EQ(decode(codec, robot_bytes({.joints_deg = {1, 2, 3, 4, 5}}), f), DecodeError::missing_joints);
  EXPECT_EQ(decode(codec, robot_bytes({.joints_deg = {1, 2, 3, 4, 5, 6, 7}}), f),
            DecodeError::missing_joints);
  abb::egm::EgmRobot short_planned = make_robot({});
  short_planned.mutable_planned()->mutable_joints()->add_joints(1.0);
  EXPECT_EQ(decode(codec, to_bytes(short_planned), f), DecodeError::missing_joints);
}

TEST(EgmCodec, RejectsNonFiniteValues) {
  EgmCodec codec;
  EgmFeedback f;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(decode(codec, robot_bytes({.joints_deg = {0, 0, nan, 0, 0, 0}}), f), DecodeError::not_finite);
  EXPECT_EQ(decode(codec, robot_bytes({.joints_deg = {0, 0, 0, 0, 0, -inf}}), f), DecodeError::not_finite);
  abb::egm::EgmRobot planned = make_robot({});
  for (int i = 0; i < 6; ++i) planned.mutable_planned()->mutable_joints()->add_joints(i == 4 ? inf : 0.0);
  EXPECT_EQ(decode(codec, to_bytes(planned), f), DecodeError::not_finite);
  abb::egm::EgmRobot pos = make_robot({});
  pos.mutable_feedback()->mutable_cartesian()->mutable_pos()->set_z(nan);
  EXPECT_EQ(decode(codec, to_bytes(pos), f), DecodeError::not_finite);
  abb::egm::EgmRobot rate = make_robot({});
  rate.set_utilizationrate(inf);
  EXPECT_EQ(decode(codec, to_bytes(rate), f), DecodeError::not_finite);
}

TEST(EgmCodec, FailedDecodeLeavesTheOutputAlone) {
  EgmCodec codec;
  EgmFeedback f;
  ASSERT_EQ(decode(codec, robot_bytes({.seqno = 4}), f), DecodeError::none);
  EXPECT_NE(decode(codec, Bytes{0xFF}, f), DecodeError::none);
  EXPECT_EQ(f.seqno, 4U);
}

TEST(EgmCodec, EncodesSensorInDegreesWithCorrectionHeader) {
  EgmCodec codec;
  orca::JointCommand c;
  c.seq = 41;
  c.t_pc_us = 5'000'999;
  c.q_ref = {std::numbers::pi, -std::numbers::pi / 2, 0.0, 1.0 * kDeg, 0.0, 0.25};
  c.qd_ref = {std::numbers::pi / 4, 0.0, 0.0, 0.0, 0.0, -1.0};
  std::vector<std::uint8_t> buffer(512);
  const EncodeResult r = codec.encode_sensor(c, true, buffer);
  ASSERT_EQ(r.error, EncodeError::none);
  abb::egm::EgmSensor sensor;
  ASSERT_TRUE(sensor.ParseFromArray(buffer.data(), static_cast<int>(r.size)));
  EXPECT_EQ(sensor.header().seqno(), 41U);
  EXPECT_EQ(sensor.header().tm(), 5000U);
  EXPECT_EQ(sensor.header().mtype(), abb::egm::EgmHeader::MSGTYPE_CORRECTION);
  ASSERT_EQ(sensor.planned().joints().joints_size(), 6);
  EXPECT_DOUBLE_EQ(sensor.planned().joints().joints(0), 180.0);
  EXPECT_DOUBLE_EQ(sensor.planned().joints().joints(1), -90.0);
  EXPECT_NEAR(sensor.planned().joints().joints(3), 1.0, 1e-12);
  EXPECT_NEAR(sensor.planned().joints().joints(5), 0.25 * 180.0 / std::numbers::pi, 1e-12);
  ASSERT_EQ(sensor.speedref().joints().joints_size(), 6);
  EXPECT_DOUBLE_EQ(sensor.speedref().joints().joints(0), 45.0);
  EXPECT_NEAR(sensor.speedref().joints().joints(5), -57.29577951308232, 1e-12);
}

TEST(EgmCodec, SpeedRefIsOptional) {
  EgmCodec codec;
  orca::JointCommand c;
  std::vector<std::uint8_t> buffer(512);
  const EncodeResult r = codec.encode_sensor(c, false, buffer);
  ASSERT_EQ(r.error, EncodeError::none);
  abb::egm::EgmSensor sensor;
  ASSERT_TRUE(sensor.ParseFromArray(buffer.data(), static_cast<int>(r.size)));
  EXPECT_FALSE(sensor.has_speedref());
  EXPECT_EQ(sensor.planned().joints().joints_size(), 6);
}

TEST(EgmCodec, EncodeRefusesNonFiniteAndSmallBuffers) {
  EgmCodec codec;
  orca::JointCommand c;
  std::vector<std::uint8_t> buffer(512, 0xEE);
  c.q_ref[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(codec.encode_sensor(c, false, buffer).error, EncodeError::not_finite);
  c.q_ref[2] = 0.0;
  c.qd_ref[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(codec.encode_sensor(c, true, buffer).error, EncodeError::not_finite);
  EXPECT_EQ(buffer[0], 0xEE);  // nothing written
  c.qd_ref[1] = 0.0;
  std::vector<std::uint8_t> small(20);
  EXPECT_EQ(codec.encode_sensor(c, true, small).error, EncodeError::buffer_too_small);
}

}  // namespace
}  // namespace cellguard::egm::test
