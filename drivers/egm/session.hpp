#pragma once

// The daemon side of an EGM link in one object: the link rules (orca::SessionRules, shared with the ORCA
// link) fed through EgmFraming. It is fed raw datagrams with their source and one tick per control cycle;
// every call takes the current CLOCK_MONOTONIC time in microseconds, so tests drive the clock. It owns no
// socket, thread or clock (the caller binds config.listen_port and sends each reply to reply_to()), and
// after construction it never allocates, throws or logs. The daemon's link thread uses the same two
// parts directly (daemon/runtime/egm_wire.hpp).
//
// The robot controller is the UDP client and owns the clock: each accepted EgmRobot is answered with
// exactly one EgmSensor, built by make_reply().

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "drivers/egm/codec.hpp"
#include "drivers/egm/framing.hpp"
#include "drivers/orca/link_config.hpp"
#include "drivers/orca/link_status.hpp"
#include "drivers/orca/samples.hpp"
#include "drivers/orca/session_rules.hpp"

namespace cellguard::egm {

inline constexpr std::uint16_t kDefaultPort = 6511;

struct EgmConfig {
  std::uint32_t robot_address = 0;  // only datagrams from here are read
  std::uint16_t robot_port = 0;     // 0: any source port (pinned to the first one for each session)
  std::uint16_t listen_port = kDefaultPort;
  std::int32_t period_us = orca::kDefaultPeriodUs;  // the controller's \SampleRate
  int timeout_periods = 5;                          // no EgmRobot this long: controlled stop, fault
  int max_bad_in_a_row = 3;                         // unparseable / incomplete / non-finite in a row: fault
  int seq_jump_margin = 10;                         // as orca::LinkConfig::seq_jump_margin
  bool send_speed_ref = true;                       // add speedRef joints to each reply
  double speed_filter_s = 0.008;                    // time constant of the joint speed estimate
  orca::JointVector max_joint_speed{};              // rad/s per joint; every entry > 0
};

// Empty when the configuration is usable, otherwise what is wrong with it.
[[nodiscard]] std::string_view validate(const EgmConfig& config) noexcept;

// The link rules' configuration for an EGM link: no round trip to grade (EGM acknowledges nothing).
[[nodiscard]] orca::LinkConfig link_config(const EgmConfig& config) noexcept;

struct EgmCounters {
  std::uint64_t wrong_source = 0;
  std::uint64_t malformed = 0;
  std::uint64_t not_finite = 0;
  std::uint64_t stale = 0;
  std::uint64_t seq_jumps = 0;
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

  // One received datagram with its source. While commanding is requested, an accepted state in
  // monitoring starts commanding when the link rules allow it (the controller's states, the link grade).
  EgmRxVerdict on_datagram(orca::Endpoint from, std::span<const std::uint8_t> bytes,
                           std::int64_t now_us) noexcept;

  // The EgmSensor answering the latest accepted EgmRobot, written to `out` (at most one per EgmRobot).
  // Commands follow `target` only while commanding; otherwise the reply holds the measured position with
  // zero speed (or, after fault_stop(), brakes along the target).
  EgmReply make_reply(const orca::JointTarget& target, std::int64_t now_us,
                      std::span<std::uint8_t> out) noexcept;

  // Exactly one call per control cycle: fresh / hold / controlled_stop, as for the ORCA link.
  orca::TickResult tick(std::int64_t now_us) noexcept { return link_.tick(now_us); }

  // Operator / supervisor: commanding is wanted (still gated by the link rules each cycle).
  void request_commanding(bool wanted) noexcept;
  // Leaves fault (a new session with seqno 0 does too). False if not in fault.
  bool clear_fault(std::int64_t now_us) noexcept { return link_.clear_fault(now_us); }

  [[nodiscard]] bool accepts_source(orca::Endpoint from) const noexcept { return link_.accepts_source(from); }

  [[nodiscard]] orca::LinkState state() const noexcept { return link_.state(); }
  [[nodiscard]] orca::LinkFault fault() const noexcept { return link_.fault(); }
  [[nodiscard]] orca::Endpoint reply_to() const noexcept { return link_.peer(); }
  [[nodiscard]] bool has_state() const noexcept { return link_.has_state(); }
  [[nodiscard]] const EgmFeedback& latest() const noexcept { return framing_.latest(); }
  // The command inside the latest reply, in rad and rad/s.
  [[nodiscard]] const orca::JointCommand& last_command() const noexcept { return command_; }
  [[nodiscard]] DecodeError last_decode_error() const noexcept { return framing_.last_decode_error(); }
  [[nodiscard]] EgmCounters counters() const noexcept;
  [[nodiscard]] const EgmConfig& config() const noexcept { return config_; }
  [[nodiscard]] orca::SessionRules& link() noexcept { return link_; }
  [[nodiscard]] const orca::SessionRules& link() const noexcept { return link_; }

 private:
  EgmConfig config_;
  orca::SessionRules link_;
  EgmFraming framing_;
  bool commanding_requested_ = false;
  orca::JointCommand command_;
  std::uint64_t replies_hold_ = 0;
};

}  // namespace cellguard::egm
