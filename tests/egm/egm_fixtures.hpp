#pragma once

// Builds EgmRobot datagrams the way a controller would, with the generated code, and reads EgmSensor
// replies back.

#include <cstdint>
#include <vector>

#include "drivers/orca/link_config.hpp"
#include "egm.pb.h"

namespace cellguard::egm::test {

inline constexpr orca::Endpoint kRobot{0x0A000002, 40000};     // 10.0.0.2
inline constexpr orca::Endpoint kStranger{0x0A000063, 40000};  // 10.0.0.99

struct RobotSpec {
  std::uint32_t seqno = 1;
  std::uint32_t tm = 1000;
  std::vector<double> joints_deg{10.0, -20.0, 30.0, -40.0, 50.0, -60.0};
  abb::egm::EgmMotorState::MotorStateType motor = abb::egm::EgmMotorState::MOTORS_ON;
  abb::egm::EgmMCIState::MCIStateType mci = abb::egm::EgmMCIState::MCI_RUNNING;
  abb::egm::EgmRapidCtrlExecState::RapidCtrlExecStateType rapid =
      abb::egm::EgmRapidCtrlExecState::RAPID_RUNNING;
  bool with_header = true;
  bool with_feedback = true;
};

inline abb::egm::EgmRobot make_robot(const RobotSpec& spec) {
  abb::egm::EgmRobot robot;
  if (spec.with_header) {
    robot.mutable_header()->set_seqno(spec.seqno);
    robot.mutable_header()->set_tm(spec.tm);
    robot.mutable_header()->set_mtype(abb::egm::EgmHeader::MSGTYPE_DATA);
  }
  if (spec.with_feedback) {
    auto* joints = robot.mutable_feedback()->mutable_joints();
    for (const double d : spec.joints_deg) joints->add_joints(d);
  }
  robot.mutable_motorstate()->set_state(spec.motor);
  robot.mutable_mcistate()->set_state(spec.mci);
  robot.mutable_rapidexecstate()->set_state(spec.rapid);
  return robot;
}

inline std::vector<std::uint8_t> to_bytes(const google::protobuf::MessageLite& message) {
  std::vector<std::uint8_t> bytes(message.ByteSizeLong());
  message.SerializeToArray(bytes.data(), static_cast<int>(bytes.size()));
  return bytes;
}

inline std::vector<std::uint8_t> robot_bytes(const RobotSpec& spec) { return to_bytes(make_robot(spec)); }

}  // namespace cellguard::egm::test
