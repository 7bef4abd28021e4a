#pragma once

// The daemon side of an EGM link as a pure state machine, the EGM counterpart of orca::OrcaLink. It is
// fed raw datagrams with their source and one tick per control cycle; every call takes the current
// CLOCK_MONOTONIC time in microseconds, so tests drive the clock. It owns no socket, thread or clock
// (the daemon binds config.listen_port and sends each reply to reply_to()), and after construction it
// never allocates, throws or logs.
//
// The robot controller is the UDP client and owns the clock: each accepted EgmRobot is answered with
// exactly one EgmSensor, built by make_reply(). State and command use the ORCA link's types.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "drivers/egm/codec.hpp"
#include "drivers/orca/link.hpp"
#include "drivers/orca/link_config.hpp"
#include "drivers/orca/link_status.hpp"
#include "drivers/orca/samples.hpp"

namespace cellguard::egm {

inline constexpr std::uint16_t kDefaultPort = 6511;

struct EgmConfig {
  std::uint32_t robot_address = 0;  // only datagrams from here are read
  std::uint16_t robot_port = 0;     // 0: any source port
  std::uint16_t listen_port = kDefaultPort;
  std::int32_t period_us = orca::kDefaultPeriodUs;  // the controller's \SampleRate
  int timeout_periods = 5;                          // no EgmRobot this long: controlled stop, fault
  int max_bad_in_a_row = 3;                         // unparseable / incomplete / non-finite in a row: fault
  bool send_speed_ref = true;                       // add speedRef joints to each reply
  orca::JointVector max_joint_speed{};              // rad/s per joint; every entry > 0
};

// Empty when the configuration is usable, otherwise what is wrong with it.
[[nodiscard]] std::string_view validate(const EgmConfig& config) noexcept;

// What became of one datagram.
enum class EgmRxVerdict : std::uint8_t {
  accepted,         // answer it now with make_reply()
  session_started,  // seqno 0 or the first packet: accepted, and the references restart at the measurement
  dropped_wrong_source,
  dropped_malformed,   // too large, unparseable, header or joints missing
  dropped_not_finite,  // NaN or Inf
  dropped_stale,       // seqno not newer than the latest of the session (duplicate, reordered)
};

struct EgmCounters {
  std::uint64_t wrong_source = 0;
  std::uint64_t malformed = 0;
  std::uint64_t not_finite = 0;
  std::uint64_t stale = 0;
  std::uint64_t accepted = 0;
  std::uint64_t sessions = 0;
  std::uint64_t replies = 0;
  std::uint64_t replies_hold = 0;  // replies at the measured position because commanding was not allowed
  std::uint64_t commands_limited = 0;
  std::uint64_t targets_invalid = 0;
  std::uint64_t missed_periods = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t bad_faults = 0;
};

struct EgmReply {
  orca::CommandOutcome outcome = orca::CommandOutcome::no_state;
  std::size_t size = 0;  // bytes of the EgmSensor in the caller's buffer; 0: send nothing
};

class EgmSession {
 public:
  // Throws std::invalid_argument if validate(config) reports a problem (set-up only).
  explicit EgmSession(const EgmConfig& config);

  // One received datagram with its source.
  EgmRxVerdict on_datagram(orca::Endpoint from, std::span<const std::uint8_t> bytes,
                           std::int64_t now_us) noexcept;

  // The EgmSensor answering the latest accepted EgmRobot, written to `out` (at most one per EgmRobot).
  // Commands follow `target` only while commanding is requested, no fault is raised and the controller
  // allows it (motors ON, MCI RUNNING, RAPID RUNNING or UNDEFINED); otherwise the reply holds the measured
  // position with zero speed.
  EgmReply make_reply(const orca::JointTarget& target, std::int64_t now_us,
                      std::span<std::uint8_t> out) noexcept;

  // Exactly one call per control cycle: fresh / hold / controlled_stop, as for the ORCA link.
  orca::TickResult tick(std::int64_t now_us) noexcept;

  // Operator / supervisor: commanding is wanted (still gated by the controller's states each cycle).
  void request_commanding(bool wanted) noexcept { commanding_requested_ = wanted; }
  // Leaves fault (a new session with seqno 0 does too). False if not in fault.
  bool clear_fault() noexcept;

  [[nodiscard]] bool accepts_source(orca::Endpoint from) const noexcept;

  // idle (no session), monitoring (replies hold), commanding (replies follow the target), fault.
  [[nodiscard]] orca::LinkState state() const noexcept;
  [[nodiscard]] orca::LinkFault fault() const noexcept { return fault_; }
  [[nodiscard]] orca::Endpoint reply_to() const noexcept { return reply_to_; }
  [[nodiscard]] bool has_state() const noexcept { return has_state_; }
  [[nodiscard]] const EgmFeedback& latest() const noexcept { return latest_; }
  // The command inside the latest reply, in rad and rad/s.
  [[nodiscard]] const orca::JointCommand& last_command() const noexcept { return command_; }
  [[nodiscard]] DecodeError last_decode_error() const noexcept { return last_error_; }
  [[nodiscard]] const EgmCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const EgmConfig& config() const noexcept { return config_; }

 private:
  [[nodiscard]] bool commanding_now() const noexcept;
  void start_session(orca::Endpoint from, std::int64_t now_us) noexcept;
  void count_bad() noexcept;
  void raise_fault(orca::LinkFault fault) noexcept;

  EgmConfig config_;
  double period_s_;
  std::int64_t timeout_us_;
  EgmCodec codec_;

  bool session_ = false;
  bool commanding_requested_ = false;
  orca::LinkFault fault_ = orca::LinkFault::none;
  orca::Endpoint reply_to_;
  EgmFeedback latest_;
  bool has_state_ = false;
  std::int64_t last_state_us_ = 0;
  bool fresh_since_tick_ = false;
  bool unanswered_ = false;
  int bad_in_a_row_ = 0;
  DecodeError last_error_ = DecodeError::none;

  orca::JointVector reference_{};  // the last commanded position while commanding
  bool reference_valid_ = false;   // false: the next command starts at the measurement (bumpless)
  std::int32_t reply_seq_ = 0;
  orca::JointCommand command_;
  EgmCounters counters_;
};

}  // namespace cellguard::egm
