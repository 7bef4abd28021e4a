#pragma once

// EGM wire codec: EgmRobot datagram -> the ORCA link's RobotState (plus the EGM-only states), and the
// ORCA link's JointCommand -> EgmSensor datagram. Units change here and nowhere else: degrees -> rad,
// deg/s -> rad/s, mm -> m on the way in, and back on the way out.
//
// After construction neither direction touches the heap for datagrams made of the declared fields: the
// protobuf messages live in an arena whose first block is owned by the codec and is reset per datagram.
// Unknown fields of the top-level EgmRobot (testSignals, measuredForce, ...) are skipped before parsing.
// Unknown fields nested inside a declared sub-message, or an enum value outside the schema, would be kept
// by protobuf in an UnknownFieldSet, which uses the heap; a real controller sends neither.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "drivers/orca/samples.hpp"

namespace cellguard::egm {

// The wire's enums, with the wire's numbers.
enum class MotorState : std::uint8_t { undefined = 0, on = 1, off = 2 };
enum class MciState : std::uint8_t { undefined = 0, error = 1, stopped = 2, running = 3 };
enum class RapidExecState : std::uint8_t { undefined = 0, stopped = 1, running = 2 };

// One decoded EgmRobot. `robot` is what the rest of the daemon reads, in the ORCA link's types:
//   q          feedBack joints, rad
//   q_ref_ctrl planned joints, rad (the measured position when the controller sends none)
//   qd, tau    zero: EgmRobot carries neither
//   seq        header seqno (bit pattern of the uint32), t_ctrl_us = header tm * 1000
//   status     motors_on if motors ON; external_control_active if MCI RUNNING and RAPID RUNNING or
//              UNDEFINED (UNDEFINED is how RAPID reads after a controller restart)
//   session_id, ack_cmd_seq, late_count, miss_count: zero, EGM has no such fields.
struct EgmFeedback {
  orca::RobotState robot;
  std::uint32_t seqno = 0;
  std::uint32_t tm_ms = 0;
  MotorState motor = MotorState::undefined;
  MciState mci = MciState::undefined;
  RapidExecState rapid = RapidExecState::undefined;
  bool has_planned = false;
  bool has_tcp_position = false;
  std::array<double, 3> tcp_position_m{};  // feedBack cartesian pos, m
  bool mci_convergence_met = false;
  double utilization_rate = 0.0;
};

// True when the controller's states allow commands other than hold.
[[nodiscard]] bool allows_commanding(const EgmFeedback& feedback) noexcept;

enum class DecodeError : std::uint8_t {
  none,
  too_large,       // longer than EgmCodec::kMaxDatagram
  unparseable,     // not a valid protobuf encoding of EgmRobot
  missing_header,  // no header, or a header without seqno
  missing_joints,  // no feedBack joints, or not exactly 6 of them (or planned joints present but not 6)
  not_finite,      // NaN or Inf in a value the daemon reads
};

enum class EncodeError : std::uint8_t {
  none,
  not_finite,  // the command holds NaN or Inf: nothing is written
  buffer_too_small,
};

struct EncodeResult {
  EncodeError error = EncodeError::none;
  std::size_t size = 0;  // bytes written
};

[[nodiscard]] std::string_view to_text(DecodeError error) noexcept;
[[nodiscard]] std::string_view to_text(EncodeError error) noexcept;

class EgmCodec {
 public:
  // A real EgmRobot is a few hundred bytes; anything much longer is not from a controller.
  static constexpr std::size_t kMaxDatagram = 2048;
  // Bounds the arena's use: the schema has no repeated messages, so a datagram of kMaxDatagram bytes
  // creates at most one object per declared sub-message plus at most kMaxDatagram / 9 doubles.
  static constexpr std::size_t kArenaBlockSize = 64 * 1024;

  EgmCodec();  // allocates the arena block (set-up)
  ~EgmCodec();
  EgmCodec(const EgmCodec&) = delete;
  EgmCodec& operator=(const EgmCodec&) = delete;

  // `out` is written only on success.
  DecodeError decode_robot(std::span<const std::uint8_t> datagram, EgmFeedback& out) noexcept;

  // EgmSensor: header (seqno = command.seq, tm = t_pc_us / 1000, mtype CORRECTION), planned joints
  // = q_ref in degrees, and speedRef joints = qd_ref in deg/s when `with_speed_ref`.
  EncodeResult encode_sensor(const orca::JointCommand& command, bool with_speed_ref,
                             std::span<std::uint8_t> out) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellguard::egm
