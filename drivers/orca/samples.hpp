#pragma once

// The three samples of the ORCA-style controller interface (docs/protocol.md), described for the LabComm
// codec. Field order and types are the wire contract: `int` is std::int32_t, `long` std::int64_t. Units SI
// (rad, rad/s, N m); times are microseconds of the sender's clock.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/labcomm/types.hpp"

namespace cellguard::orca {

inline constexpr std::size_t kJoints = 6;
inline constexpr std::int32_t kProtocolVersion = 1;
inline constexpr std::int32_t kDefaultPeriodUs = 4000;  // 250 Hz

using JointVector = std::array<double, kJoints>;

// Bit numbers of robot_state.status.
enum class StatusBit : std::uint8_t {
  motors_on = 0,
  external_control_active = 1,
  emergency_stop = 2,
  servo_fault = 3,
  in_hold = 4,
};

[[nodiscard]] constexpr std::int32_t status_mask(StatusBit bit) noexcept {
  return std::int32_t{1} << static_cast<std::uint8_t>(bit);
}
[[nodiscard]] constexpr bool has_status(std::int32_t status, StatusBit bit) noexcept {
  return (status & status_mask(bit)) != 0;
}

// joint_command.mode.
enum class CommandMode : std::int32_t {
  hold = 0,
  position = 1,
  position_velocity = 2,
  position_velocity_torque = 3,
};

// session.kind.
enum class SessionKind : std::int32_t {
  hello = 1,   // controller -> daemon: starts a session
  accept = 2,  // daemon -> controller
  reject = 3,  // daemon -> controller, text says why
  bye = 4,     // either way: ends the session
};

// Controller -> daemon, every period.
struct RobotState {
  static constexpr std::string_view labcomm_name = "robot_state";
  std::int32_t session_id = 0;
  std::int32_t seq = 0;
  std::int64_t t_ctrl_us = 0;
  std::int32_t ack_cmd_seq = 0;  // seq of the last joint_command the controller received
  std::int32_t status = 0;       // StatusBit flags
  std::int32_t late_count = 0;   // commands the controller received after its deadline (session total)
  std::int32_t miss_count = 0;   // periods without any command (session total)
  JointVector q{};               // rad
  JointVector qd{};              // rad/s
  JointVector tau{};             // N m
  JointVector q_ref_ctrl{};      // rad, the reference the controller is applying

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("session_id", self.session_id);
    visit("seq", self.seq);
    visit("t_ctrl_us", self.t_ctrl_us);
    visit("ack_cmd_seq", self.ack_cmd_seq);
    visit("status", self.status);
    visit("late_count", self.late_count);
    visit("miss_count", self.miss_count);
    visit("q", self.q);
    visit("qd", self.qd);
    visit("tau", self.tau);
    visit("q_ref_ctrl", self.q_ref_ctrl);
  }
  friend bool operator==(const RobotState&, const RobotState&) = default;
};

// Daemon -> controller, exactly one answer per robot_state.
struct JointCommand {
  static constexpr std::string_view labcomm_name = "joint_command";
  std::int32_t session_id = 0;
  std::int32_t seq = 0;
  std::int32_t echo_state_seq = 0;  // seq of the robot_state this command answers
  std::int64_t t_pc_us = 0;         // daemon clock when the command was made
  std::int32_t mode = 0;            // CommandMode
  JointVector q_ref{};              // rad
  JointVector qd_ref{};             // rad/s
  JointVector tau_ff{};             // N m
  double speed_scale = 1.0;
  std::int32_t flags = 0;

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("session_id", self.session_id);
    visit("seq", self.seq);
    visit("echo_state_seq", self.echo_state_seq);
    visit("t_pc_us", self.t_pc_us);
    visit("mode", self.mode);
    visit("q_ref", self.q_ref);
    visit("qd_ref", self.qd_ref);
    visit("tau_ff", self.tau_ff);
    visit("speed_scale", self.speed_scale);
    visit("flags", self.flags);
  }
  friend bool operator==(const JointCommand&, const JointCommand&) = default;
};

// Both ways: session start, answer and end.
struct Session {
  static constexpr std::string_view labcomm_name = "session";
  static constexpr std::size_t kTextCapacity = 200;
  std::int32_t kind = 0;  // SessionKind
  std::int32_t session_id = 0;
  std::int32_t protocol_version = 0;
  std::int32_t period_us = 0;
  std::int32_t n_joints = 0;
  labcomm::BoundedString<kTextCapacity> text;

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("kind", self.kind);
    visit("session_id", self.session_id);
    visit("protocol_version", self.protocol_version);
    visit("period_us", self.period_us);
    visit("n_joints", self.n_joints);
    visit("text", self.text);
  }
  friend bool operator==(const Session&, const Session&) = default;
};

}  // namespace cellguard::orca
