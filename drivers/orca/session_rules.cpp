#include "drivers/orca/session_rules.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "drivers/orca/sequence.hpp"
#include "drivers/orca/speed_limit.hpp"

namespace cellguard::orca {
namespace {

bool all_finite(const JointVector& v) noexcept {
  for (const double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

bool state_finite(const RobotState& s) noexcept {
  return all_finite(s.q) && all_finite(s.qd) && all_finite(s.tau) && all_finite(s.q_ref_ctrl);
}

bool status_allows_commanding(std::int32_t status) noexcept {
  return has_status(status, StatusBit::motors_on) && has_status(status, StatusBit::external_control_active) &&
         !has_status(status, StatusBit::emergency_stop) && !has_status(status, StatusBit::servo_fault);
}

const LinkConfig& checked(const LinkConfig& config) {
  if (const std::string_view problem = validate(config); !problem.empty()) {
    throw std::invalid_argument("orca link configuration: " + std::string(problem));
  }
  return config;
}

}  // namespace

SessionRules::SessionRules(const LinkConfig& config)
    : config_(checked(config)),
      period_s_(static_cast<double>(config.period_us) * 1e-6),
      timeout_us_(static_cast<std::int64_t>(config.timeout_periods) * config.period_us) {}

bool SessionRules::accepts_source(Endpoint from) const noexcept {
  return from.address == config_.controller_address &&
         (config_.controller_port == 0 || from.port == config_.controller_port);
}

bool SessionRules::session_active() const noexcept {
  return state_ == LinkState::monitoring || state_ == LinkState::commanding;
}

// A session lives until it ends or times out; a timed-out one may be replaced by a new peer's hello.
bool SessionRules::session_live() const noexcept {
  return session_id_ != 0 && fault_ != LinkFault::comm_timeout;
}

bool SessionRules::from_peer(Endpoint from) const noexcept {
  return accepts_source(from) && (session_id_ == 0 || from == peer_);
}

bool SessionRules::may_decode(Endpoint from) const noexcept {
  return accepts_source(from) && (!session_live() || from == peer_);
}

// Strangers never count towards a fault: they must not be able to end or disturb a session.
RxVerdict SessionRules::drop_stranger() noexcept {
  ++counters_.wrong_source;
  return RxVerdict::dropped_wrong_source;
}

std::int64_t SessionRules::timeout_due_us() const noexcept {
  return session_active() ? last_state_us_ + timeout_us_ : 0;
}

RxVerdict SessionRules::on_robot_state(Endpoint from, const RobotState& state, std::int64_t now_us) noexcept {
  if (!from_peer(from)) return drop_stranger();
  if (session_id_ == 0 || state.session_id != session_id_) {
    ++counters_.wrong_session;
    count_bad();
    return RxVerdict::dropped_wrong_session;
  }
  if (!state_finite(state)) {
    ++counters_.not_finite;
    count_bad();
    return RxVerdict::dropped_not_finite;
  }
  // Duplicates and reordering are ordinary network behaviour, not a sign of a broken peer: they are
  // counted but do not count towards the bad-in-a-row fault.
  if (has_state_ && !seq_newer(state.seq, latest_.seq)) {
    ++counters_.stale;
    return RxVerdict::dropped_stale;
  }
  // The controller counts one seq per period: a state further ahead than the time since the latest one
  // explains is forged or broken, and accepting it would make every honest state after it stale.
  if (has_state_) {
    const std::int64_t elapsed_periods = (now_us - last_state_us_) / config_.period_us;
    if (seq_distance(latest_.seq, state.seq) > elapsed_periods + 1 + config_.seq_jump_margin) {
      ++counters_.seq_jumps;
      count_bad();
      return RxVerdict::dropped_seq_jump;
    }
  }

  bad_in_a_row_ = 0;
  if (has_state_ && state.late_count != latest_.late_count) cycle_late_ = true;
  measure_round_trip(state, now_us);
  latest_ = state;
  has_state_ = true;
  last_state_us_ = now_us;
  fresh_since_tick_ = true;
  unanswered_ = true;
  state_since_fault_ = true;
  ++counters_.states_accepted;

  if (state_ == LinkState::commanding && !status_allows_commanding(state.status)) {
    state_ = LinkState::monitoring;
    reference_valid_ = false;
    ++counters_.status_drops;
  }
  return RxVerdict::state_accepted;
}

RejectReason SessionRules::check_hello(const Session& hello) const noexcept {
  if (hello.session_id == 0) return RejectReason::invalid_session_id;
  if (hello.protocol_version != config_.protocol_version) return RejectReason::wrong_protocol_version;
  if (hello.n_joints != static_cast<std::int32_t>(kJoints)) return RejectReason::wrong_joint_count;
  if (hello.period_us != config_.period_us) return RejectReason::wrong_period;
  return RejectReason::none;
}

RxVerdict SessionRules::on_session(Endpoint from, const Session& message, std::int64_t now_us,
                                   Session& reply) noexcept {
  const auto kind = static_cast<SessionKind>(message.kind);
  // Only the session's peer speaks for it; a new peer's hello only once the session has timed out.
  if (kind == SessionKind::hello ? !may_decode(from) : !from_peer(from)) return drop_stranger();
  switch (kind) {
    case SessionKind::hello: {
      reply_to_ = from;
      const RejectReason reason = check_hello(message);
      if (reason != RejectReason::none) {
        last_reject_ = reason;
        ++counters_.hellos_rejected;
        // The controller has abandoned any earlier session by saying hello again.
        if (session_active()) end_session();
        fill_reply(SessionKind::reject, message.session_id, reason, reply);
        return RxVerdict::session_rejected;
      }
      // A repeated hello of the running session means our accept was lost: accept again, keep going.
      // A hello from a new port (only after a timeout) is a new session whatever its id.
      if (message.session_id != session_id_ || state_ == LinkState::idle || from != peer_) {
        start_session(from, message.session_id, now_us);
      }
      fill_reply(SessionKind::accept, message.session_id, RejectReason::none, reply);
      return RxVerdict::session_accepted;
    }
    case SessionKind::bye:
      if (session_id_ != 0 && message.session_id == session_id_) {
        ++counters_.byes;
        end_session();
        return RxVerdict::session_ended;
      }
      ++counters_.wrong_session;
      count_bad();
      return RxVerdict::dropped_wrong_session;
    case SessionKind::accept:
    case SessionKind::reject:
    default:
      // Only the daemon sends these: from the controller they make no sense.
      ++counters_.malformed;
      count_bad();
      return RxVerdict::dropped_malformed;
  }
}

RxVerdict SessionRules::on_definitions(Endpoint from) noexcept {
  if (!may_decode(from)) return drop_stranger();
  // Deliberately no reset of bad_in_a_row_: periodic definitions between bad states must not hide them.
  return RxVerdict::definitions;
}

RxVerdict SessionRules::on_malformed(Endpoint from) noexcept {
  if (!from_peer(from)) return drop_stranger();
  ++counters_.malformed;
  count_bad();
  return RxVerdict::dropped_malformed;
}

RxVerdict SessionRules::on_not_finite(Endpoint from) noexcept {
  if (!from_peer(from)) return drop_stranger();
  ++counters_.not_finite;
  count_bad();
  return RxVerdict::dropped_not_finite;
}

TickResult SessionRules::tick(std::int64_t now_us) noexcept {
  if (state_ == LinkState::idle) return {TickAction::none, 0};
  const bool fresh = fresh_since_tick_;
  quality_.record(fresh, cycle_late_, cycle_rtt_us_);
  fresh_since_tick_ = false;
  cycle_late_ = false;
  cycle_rtt_us_ = kNoRoundTrip;
  if (fresh) return {TickAction::fresh, 0};

  ++counters_.missed_periods;
  const std::int64_t age_us = now_us - last_state_us_;
  const int missing = static_cast<int>(age_us / config_.period_us);
  if (state_ == LinkState::fault) {
    // The controller has stopped on its own by now: braking along the old reference would be stale.
    if (age_us >= timeout_us_) reference_valid_ = false;
    return {TickAction::controlled_stop, missing};
  }
  // ">=": the stop is decided no later than the limit, not one tick after it.
  if (age_us >= timeout_us_) {
    ++counters_.timeouts;
    raise_fault(LinkFault::comm_timeout);
    return {TickAction::controlled_stop, missing};
  }
  return {TickAction::hold, missing};
}

CommandOutcome SessionRules::make_command(const JointTarget& target, std::int64_t now_us,
                                          JointCommand& out) noexcept {
  if (!unanswered_) return CommandOutcome::no_state;
  unanswered_ = false;

  command_seq_ = seq_next(command_seq_);
  out.session_id = session_id_;
  out.seq = command_seq_;
  out.echo_state_seq = latest_.seq;
  out.t_pc_us = now_us;
  out.tau_ff.fill(0.0);
  out.speed_scale = 1.0;
  out.flags = 0;

  CommandOutcome outcome = CommandOutcome::hold;
  // After fault_stop() the reference stays valid: the robot brakes along the caller's target.
  const bool stopping = state_ == LinkState::fault && reference_valid_;
  if (state_ != LinkState::commanding && !stopping) {
    out.mode = static_cast<std::int32_t>(CommandMode::hold);
    out.q_ref = latest_.q;
    out.qd_ref.fill(0.0);
  } else {
    out.mode = static_cast<std::int32_t>(CommandMode::position_velocity);
    if (!reference_valid_) {
      // Bumpless: the first reference is where the robot is, whatever the target says.
      reference_ = latest_.q;
      reference_valid_ = true;
      out.qd_ref.fill(0.0);
      outcome = CommandOutcome::bumpless;
    } else if (!all_finite(target.q) || !all_finite(target.qd)) {
      out.qd_ref.fill(0.0);
      ++counters_.targets_invalid;
      outcome = CommandOutcome::target_invalid;
    } else {
      JointVector next{};
      const bool limited = limit_step(reference_, target.q, config_.max_joint_speed, period_s_, next);
      reference_ = next;
      out.qd_ref = target.qd;
      clamp_velocity(config_.max_joint_speed, out.qd_ref);
      if (limited) ++counters_.commands_limited;
      outcome = limited ? CommandOutcome::speed_limited : CommandOutcome::as_requested;
    }
    out.q_ref = reference_;
  }

  in_flight_[next_in_flight_] = SentCommand{out.seq, now_us, true};
  next_in_flight_ = (next_in_flight_ + 1) % kInFlight;
  ++counters_.commands;
  return outcome;
}

CommandingOutcome SessionRules::start_commanding() noexcept {
  if (state_ == LinkState::commanding) return CommandingOutcome::started;
  if (state_ != LinkState::monitoring) return CommandingOutcome::not_monitoring;
  if (!has_state_ || !status_allows_commanding(latest_.status)) return CommandingOutcome::status_not_ready;
  if (quality().grade < LinkGrade::good) return CommandingOutcome::quality_too_low;
  state_ = LinkState::commanding;
  reference_valid_ = false;
  return CommandingOutcome::started;
}

void SessionRules::stop_commanding() noexcept {
  reference_valid_ = false;  // also ends the braking after fault_stop(): hold from here on
  if (state_ == LinkState::commanding) state_ = LinkState::monitoring;
}

bool SessionRules::clear_fault(std::int64_t now_us) noexcept {
  if (state_ != LinkState::fault) return false;
  fault_ = LinkFault::none;
  bad_in_a_row_ = 0;
  const bool alive = session_id_ != 0 && has_state_ && now_us - last_state_us_ < timeout_us_;
  state_ = alive ? LinkState::monitoring : LinkState::idle;
  if (!alive) end_session();
  return true;
}

RearmOutcome SessionRules::rearm(std::int64_t now_us) noexcept {
  if (state_ != LinkState::fault) return RearmOutcome::not_in_fault;
  if (session_id_ == 0 || !state_since_fault_ || now_us - last_state_us_ >= timeout_us_) {
    return RearmOutcome::states_missing;
  }
  if (bad_in_a_row_ != 0) return RearmOutcome::bad_datagrams;
  fault_ = LinkFault::none;
  state_ = LinkState::monitoring;
  reference_valid_ = false;  // commanding starts bumplessly again
  ++counters_.rearms;
  return RearmOutcome::rearmed;
}

void SessionRules::fault_stop(LinkFault fault) noexcept {
  if (state_ == LinkState::fault) return;
  state_ = LinkState::fault;
  fault_ = fault;
  state_since_fault_ = false;
}

bool SessionRules::definitions_due(std::int64_t now_us) const noexcept {
  return state_ != LinkState::idle && definitions_.due(now_us);
}

void SessionRules::start_session(Endpoint from, std::int32_t session_id, std::int64_t now_us) noexcept {
  state_ = LinkState::monitoring;
  fault_ = LinkFault::none;
  session_id_ = session_id;
  reply_to_ = from;
  peer_ = from;
  has_state_ = false;
  latest_ = RobotState{};
  last_state_us_ = now_us;  // the timeout runs from the hello until the first state
  fresh_since_tick_ = false;
  unanswered_ = false;
  bad_in_a_row_ = 0;
  reference_valid_ = false;
  command_seq_ = 0;
  forget_in_flight();
  cycle_rtt_us_ = kNoRoundTrip;
  cycle_late_ = false;
  quality_.reset();
  definitions_.restart();
  ++counters_.hellos_accepted;
}

void SessionRules::end_session() noexcept {
  // A fault outlives its session: only clear_fault() or a new hello leaves it.
  if (state_ != LinkState::fault) state_ = LinkState::idle;
  session_id_ = 0;
  has_state_ = false;
  unanswered_ = false;
  fresh_since_tick_ = false;
  reference_valid_ = false;
  forget_in_flight();
  quality_.reset();
}

void SessionRules::measure_round_trip(const RobotState& state, std::int64_t now_us) noexcept {
  if (has_state_ && seq_distance(latest_.seq, state.seq) != 1) forget_in_flight();
  for (SentCommand& c : in_flight_) {
    if (!c.pending) continue;
    if (c.seq == state.ack_cmd_seq) cycle_rtt_us_ = now_us - c.sent_us;
    // The ack names only the newest command received: older ones can no longer be timed.
    if (!seq_newer(c.seq, state.ack_cmd_seq)) c.pending = false;
  }
}

void SessionRules::forget_in_flight() noexcept {
  for (SentCommand& c : in_flight_) c.pending = false;
}

void SessionRules::count_bad() noexcept {
  // Without a session there is nothing to protect; drops are still counted by the caller. In fault the
  // run is still counted: rearm() refuses while the peer's datagrams are bad.
  if (session_id_ == 0) return;
  ++bad_in_a_row_;
  if (session_active() && bad_in_a_row_ >= config_.max_bad_in_a_row) {
    ++counters_.bad_faults;
    raise_fault(LinkFault::bad_datagrams);
  }
}

void SessionRules::raise_fault(LinkFault fault) noexcept {
  if (state_ == LinkState::fault) return;
  state_ = LinkState::fault;
  fault_ = fault;
  reference_valid_ = false;
  state_since_fault_ = false;
}

void SessionRules::fill_reply(SessionKind kind, std::int32_t session_id, RejectReason reason,
                              Session& reply) const noexcept {
  reply.kind = static_cast<std::int32_t>(kind);
  reply.session_id = session_id;
  reply.protocol_version = config_.protocol_version;
  reply.period_us = config_.period_us;
  reply.n_joints = static_cast<std::int32_t>(kJoints);
  reply.text.clear();
  (void)reply.text.assign(to_text(reason));
}

}  // namespace cellguard::orca
