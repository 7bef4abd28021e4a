#pragma once

// The session rules of the controller link, the daemon's side, as a pure state machine (docs/protocol.md):
// who may start a session, which datagrams count, the comm timeout, the link quality, when commanding may
// start and what a fault stops. Protocol-neutral: the ORCA-style codec and the EGM framing both feed it
// (it lives here because the ORCA-style link came first and its types are the rules' vocabulary). It is fed
// decoded datagrams (or the news that one failed to decode) with their source address, and one tick per
// control cycle; every call takes the current CLOCK_MONOTONIC time in microseconds, so tests drive the clock.
// It owns no socket, thread or clock, and after construction it never allocates, throws or logs.

#include <array>
#include <cstddef>
#include <cstdint>

#include "drivers/orca/definition_schedule.hpp"
#include "drivers/orca/link_config.hpp"
#include "drivers/orca/link_quality.hpp"
#include "drivers/orca/link_status.hpp"
#include "drivers/orca/samples.hpp"

namespace cellguard::orca {

// What the control step wants the robot to do in this cycle.
struct JointTarget {
  JointVector q{};   // rad
  JointVector qd{};  // rad/s
};

struct TickResult {
  TickAction action = TickAction::none;
  int missing_periods = 0;  // whole periods since the last fresh state
};

class SessionRules {
 public:
  // Throws std::invalid_argument if validate(config) reports a problem (set-up only).
  explicit SessionRules(const LinkConfig& config);

  // --- datagrams, each with its source ---------------------------------------------------------------
  RxVerdict on_robot_state(Endpoint from, const RobotState& state, std::int64_t now_us) noexcept;
  // For hello (accepted or rejected), `reply` is the session message to send to reply_to().
  RxVerdict on_session(Endpoint from, const Session& message, std::int64_t now_us, Session& reply) noexcept;
  // VERSION, SAMPLE_DEF or a skipped system packet.
  RxVerdict on_definitions(Endpoint from) noexcept;
  // A datagram that did not decode (any codec error), or a sample this side does not expect.
  RxVerdict on_malformed(Endpoint from) noexcept;
  // A datagram that decoded but carries a NaN or an infinity where the codec checks it (EGM's decoder
  // refuses those itself): counted as not finite, like a RobotState that is not.
  RxVerdict on_not_finite(Endpoint from) noexcept;

  // --- once per control cycle ----------------------------------------------------------------------
  // Exactly one call per cycle: after the fresh state was answered, or at the cycle's own deadline.
  TickResult tick(std::int64_t now_us) noexcept;

  // The answer to the latest accepted state; at most one per state.
  CommandOutcome make_command(const JointTarget& target, std::int64_t now_us, JointCommand& out) noexcept;

  // --- operator / supervisor ------------------------------------------------------------------------
  CommandingOutcome start_commanding() noexcept;
  void stop_commanding() noexcept;
  // Leaves fault: to monitoring if the session's states are still fresh, else to idle. False if not in fault.
  bool clear_fault(std::int64_t now_us) noexcept;
  // The operator's acknowledgement: leaves fault for monitoring within the same session, only once the
  // cause has gone (states of the session again since the fault, not timed out, the latest datagram good).
  RearmOutcome rearm(std::int64_t now_us) noexcept;
  // A controlled stop for a cause outside the link (the control step stopped answering). Unlike the link's
  // own faults the reference stays valid: commands keep mode position+velocity and follow the braking
  // target the caller passes to make_command(), so the robot stops from where it was commanded.
  void fault_stop(LinkFault fault) noexcept;

  // VERSION and SAMPLE_DEFs to (re)send now? Call mark_definitions_sent() after sending them.
  [[nodiscard]] bool definitions_due(std::int64_t now_us) const noexcept;
  void mark_definitions_sent(std::int64_t now_us) noexcept { definitions_.mark_sent(now_us); }

  // True for the configured controller address (and port, if configured).
  [[nodiscard]] bool accepts_source(Endpoint from) const noexcept;
  // Worth decoding: from the configured source and, while a session lives, from its peer. A hello of a
  // new peer is decoded only once the running session has timed out.
  [[nodiscard]] bool may_decode(Endpoint from) const noexcept;

  // --- observation ------------------------------------------------------------------------------------
  [[nodiscard]] LinkState state() const noexcept { return state_; }
  [[nodiscard]] LinkFault fault() const noexcept { return fault_; }
  [[nodiscard]] RejectReason last_reject_reason() const noexcept { return last_reject_; }
  [[nodiscard]] std::int32_t session_id() const noexcept { return session_id_; }
  [[nodiscard]] Endpoint reply_to() const noexcept { return reply_to_; }
  // Where commands and definitions go: the address and port of the accepted hello, pinned for the session.
  [[nodiscard]] Endpoint peer() const noexcept { return peer_; }
  // While true every datagram not from peer() is dropped (wrong source), so the socket may filter them
  // itself; false without a session and once it timed out, when a hello of a new port may be read.
  [[nodiscard]] bool peer_pinned() const noexcept { return session_live(); }
  // CLOCK_MONOTONIC us at which tick() must run to decide the comm timeout in time; 0 without a session.
  [[nodiscard]] std::int64_t timeout_due_us() const noexcept;
  [[nodiscard]] bool has_state() const noexcept { return has_state_; }
  [[nodiscard]] const RobotState& latest_state() const noexcept { return latest_; }
  [[nodiscard]] const LinkCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] QualityReport quality() const noexcept { return quality_.report(config_.quality); }
  [[nodiscard]] const LinkConfig& config() const noexcept { return config_; }

 private:
  [[nodiscard]] bool session_active() const noexcept;
  [[nodiscard]] bool session_live() const noexcept;
  [[nodiscard]] bool from_peer(Endpoint from) const noexcept;
  RxVerdict drop_stranger() noexcept;
  RejectReason check_hello(const Session& hello) const noexcept;
  void start_session(Endpoint from, std::int32_t session_id, std::int64_t now_us) noexcept;
  void end_session() noexcept;
  void count_bad() noexcept;
  void raise_fault(LinkFault fault) noexcept;
  void measure_round_trip(const RobotState& state, std::int64_t now_us) noexcept;
  void forget_in_flight() noexcept;
  void fill_reply(SessionKind kind, std::int32_t session_id, RejectReason reason,
                  Session& reply) const noexcept;

  LinkConfig config_;
  double period_s_;
  std::int64_t timeout_us_;

  LinkState state_ = LinkState::idle;
  LinkFault fault_ = LinkFault::none;
  RejectReason last_reject_ = RejectReason::none;
  std::int32_t session_id_ = 0;
  Endpoint reply_to_;
  Endpoint peer_;

  RobotState latest_;
  bool has_state_ = false;
  std::int64_t last_state_us_ = 0;  // when the latest state (or the hello) arrived
  bool fresh_since_tick_ = false;
  bool unanswered_ = false;
  int bad_in_a_row_ = 0;
  bool state_since_fault_ = false;  // a state of the session arrived after the fault: rearm() may clear it

  JointVector reference_{};  // the last commanded q_ref while commanding
  bool reference_valid_ = false;
  std::int32_t command_seq_ = 0;

  // Round trip: from sending a command to the first state that acknowledges it. A few commands may be in
  // flight when the link is slow; a lost state voids them, since the first acknowledging state is unknown.
  struct SentCommand {
    std::int32_t seq = 0;
    std::int64_t sent_us = 0;
    bool pending = false;
  };
  static constexpr std::size_t kInFlight = 4;
  std::array<SentCommand, kInFlight> in_flight_{};
  std::size_t next_in_flight_ = 0;
  std::int64_t cycle_rtt_us_ = kNoRoundTrip;
  bool cycle_late_ = false;

  QualityWindow quality_;
  DefinitionSchedule definitions_;
  LinkCounters counters_;
};

}  // namespace cellguard::orca
