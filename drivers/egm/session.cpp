#include "drivers/egm/session.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "drivers/orca/sequence.hpp"
#include "drivers/orca/speed_limit.hpp"

namespace cellguard::egm {
namespace {

bool all_finite(const orca::JointVector& v) noexcept {
  for (const double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

const EgmConfig& checked(const EgmConfig& config) {
  if (const std::string_view problem = validate(config); !problem.empty()) {
    throw std::invalid_argument("egm configuration: " + std::string(problem));
  }
  return config;
}

}  // namespace

std::string_view validate(const EgmConfig& config) noexcept {
  if (config.robot_address == 0) return "robot_address must be set";
  if (config.listen_port == 0) return "listen_port must not be 0";
  if (config.period_us <= 0) return "period_us must be > 0";
  if (config.timeout_periods < 1) return "timeout_periods must be >= 1";
  if (config.max_bad_in_a_row < 1) return "max_bad_in_a_row must be >= 1";
  for (const double s : config.max_joint_speed) {
    if (!std::isfinite(s) || s <= 0.0) return "max_joint_speed: every entry must be finite and > 0";
  }
  return {};
}

EgmSession::EgmSession(const EgmConfig& config)
    : config_(checked(config)),
      period_s_(static_cast<double>(config.period_us) * 1e-6),
      timeout_us_(static_cast<std::int64_t>(config.timeout_periods) * config.period_us) {}

bool EgmSession::accepts_source(orca::Endpoint from) const noexcept {
  return from.address == config_.robot_address &&
         (config_.robot_port == 0 || from.port == config_.robot_port);
}

bool EgmSession::commanding_now() const noexcept {
  return session_ && has_state_ && fault_ == orca::LinkFault::none && commanding_requested_ &&
         allows_commanding(latest_);
}

orca::LinkState EgmSession::state() const noexcept {
  if (fault_ != orca::LinkFault::none) return orca::LinkState::fault;
  if (!session_) return orca::LinkState::idle;
  return commanding_now() ? orca::LinkState::commanding : orca::LinkState::monitoring;
}

EgmRxVerdict EgmSession::on_datagram(orca::Endpoint from, std::span<const std::uint8_t> bytes,
                                     std::int64_t now_us) noexcept {
  if (!accepts_source(from)) {
    ++counters_.wrong_source;
    return EgmRxVerdict::dropped_wrong_source;
  }
  EgmFeedback feedback;
  last_error_ = codec_.decode_robot(bytes, feedback);
  if (last_error_ == DecodeError::not_finite) {
    ++counters_.not_finite;
    count_bad();
    return EgmRxVerdict::dropped_not_finite;
  }
  if (last_error_ != DecodeError::none) {
    ++counters_.malformed;
    count_bad();
    return EgmRxVerdict::dropped_malformed;
  }

  // seqno 0 is the controller starting over; the first packet (also the first after a timeout ended the
  // session) starts a session too.
  const bool new_session = !session_ || feedback.seqno == 0;
  if (!new_session && has_state_ && !orca::seq_newer(feedback.robot.seq, latest_.robot.seq)) {
    // Duplicates and reordering are ordinary UDP behaviour: counted, not held against the peer.
    ++counters_.stale;
    return EgmRxVerdict::dropped_stale;
  }
  if (new_session) start_session(from, now_us);

  bad_in_a_row_ = 0;
  latest_ = feedback;
  has_state_ = true;
  last_state_us_ = now_us;
  fresh_since_tick_ = true;
  unanswered_ = true;
  ++counters_.accepted;
  // Re-entering commanding later must start from the measurement again.
  if (!commanding_now()) reference_valid_ = false;
  return new_session ? EgmRxVerdict::session_started : EgmRxVerdict::accepted;
}

EgmReply EgmSession::make_reply(const orca::JointTarget& target, std::int64_t now_us,
                                std::span<std::uint8_t> out) noexcept {
  if (!unanswered_) return {orca::CommandOutcome::no_state, 0};

  orca::JointCommand c;
  c.seq = orca::seq_next(reply_seq_);
  c.echo_state_seq = latest_.robot.seq;
  c.t_pc_us = now_us;

  orca::CommandOutcome outcome = orca::CommandOutcome::hold;
  if (!commanding_now()) {
    c.mode = static_cast<std::int32_t>(orca::CommandMode::hold);
    c.q_ref = latest_.robot.q;
    reference_valid_ = false;
  } else {
    c.mode = static_cast<std::int32_t>(orca::CommandMode::position_velocity);
    if (!reference_valid_) {
      // Bumpless: the first reference is where the robot is, with zero speed, whatever the target says.
      reference_ = latest_.robot.q;
      reference_valid_ = true;
      outcome = orca::CommandOutcome::bumpless;
    } else if (!all_finite(target.q) || !all_finite(target.qd)) {
      outcome = orca::CommandOutcome::target_invalid;
    } else {
      orca::JointVector next{};
      const bool limited = orca::limit_step(reference_, target.q, config_.max_joint_speed, period_s_, next);
      reference_ = next;
      c.qd_ref = target.qd;
      orca::clamp_velocity(config_.max_joint_speed, c.qd_ref);
      outcome = limited ? orca::CommandOutcome::speed_limited : orca::CommandOutcome::as_requested;
    }
    c.q_ref = reference_;
  }

  const EncodeResult encoded = codec_.encode_sensor(c, config_.send_speed_ref, out);
  if (encoded.error != EncodeError::none) return {orca::CommandOutcome::no_state, 0};

  unanswered_ = false;
  reply_seq_ = c.seq;
  command_ = c;
  ++counters_.replies;
  if (outcome == orca::CommandOutcome::hold) ++counters_.replies_hold;
  if (outcome == orca::CommandOutcome::speed_limited) ++counters_.commands_limited;
  if (outcome == orca::CommandOutcome::target_invalid) ++counters_.targets_invalid;
  return {outcome, encoded.size};
}

orca::TickResult EgmSession::tick(std::int64_t now_us) noexcept {
  const bool fresh = fresh_since_tick_;
  fresh_since_tick_ = false;
  if (fresh) return {orca::TickAction::fresh, 0};
  if (!has_state_) return {orca::TickAction::none, 0};

  ++counters_.missed_periods;
  const std::int64_t age_us = now_us - last_state_us_;
  const int missing = static_cast<int>(age_us / config_.period_us);
  if (fault_ != orca::LinkFault::none) return {orca::TickAction::controlled_stop, missing};
  // ">=": the stop is decided no later than the limit, not one tick after it.
  if (age_us >= timeout_us_) {
    ++counters_.timeouts;
    raise_fault(orca::LinkFault::comm_timeout);
    session_ = false;  // the next EgmRobot starts a new session
    return {orca::TickAction::controlled_stop, missing};
  }
  return {orca::TickAction::hold, missing};
}

bool EgmSession::clear_fault() noexcept {
  if (fault_ == orca::LinkFault::none) return false;
  fault_ = orca::LinkFault::none;
  bad_in_a_row_ = 0;
  reference_valid_ = false;
  return true;
}

void EgmSession::start_session(orca::Endpoint from, std::int64_t now_us) noexcept {
  session_ = true;
  fault_ = orca::LinkFault::none;
  reply_to_ = from;
  has_state_ = false;
  last_state_us_ = now_us;
  unanswered_ = false;
  bad_in_a_row_ = 0;
  reference_valid_ = false;
  ++counters_.sessions;
}

void EgmSession::count_bad() noexcept {
  // Without a session there is nothing to protect; drops are still counted by the caller.
  if (!session_) return;
  if (++bad_in_a_row_ >= config_.max_bad_in_a_row) {
    ++counters_.bad_faults;
    raise_fault(orca::LinkFault::bad_datagrams);
  }
}

void EgmSession::raise_fault(orca::LinkFault fault) noexcept {
  if (fault_ != orca::LinkFault::none) return;
  fault_ = fault;
  reference_valid_ = false;
}

}  // namespace cellguard::egm
