#include "drivers/egm/session.hpp"

#include <stdexcept>
#include <string>

namespace cellguard::egm {
namespace {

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
  if (!(config.speed_filter_s >= 0.0 && config.speed_filter_s <= 1.0)) {
    return "speed_filter_s must be between 0 and 1 s";
  }
  return orca::validate(link_config(config));
}

orca::LinkConfig link_config(const EgmConfig& config) noexcept {
  orca::LinkConfig link;
  link.controller_address = config.robot_address;
  link.controller_port = config.robot_port;
  link.period_us = config.period_us;
  link.timeout_periods = config.timeout_periods;
  link.max_bad_in_a_row = config.max_bad_in_a_row;
  link.seq_jump_margin = config.seq_jump_margin;
  link.max_joint_speed = config.max_joint_speed;
  link.quality.needs_round_trip = false;
  return link;
}

EgmSession::EgmSession(const EgmConfig& config)
    : config_(checked(config)),
      link_(link_config(config)),
      framing_(config.period_us, config.speed_filter_s) {}

void EgmSession::request_commanding(bool wanted) noexcept {
  commanding_requested_ = wanted;
  if (!wanted) link_.stop_commanding();
}

EgmRxVerdict EgmSession::on_datagram(orca::Endpoint from, std::span<const std::uint8_t> bytes,
                                     std::int64_t now_us) noexcept {
  const EgmRxVerdict verdict = framing_.receive(from, bytes, now_us, link_);
  const bool accepted = verdict == EgmRxVerdict::accepted || verdict == EgmRxVerdict::session_started;
  if (accepted && commanding_requested_ && link_.state() == orca::LinkState::monitoring) {
    (void)link_.start_commanding();
  }
  return verdict;
}

EgmReply EgmSession::make_reply(const orca::JointTarget& target, std::int64_t now_us,
                                std::span<std::uint8_t> out) noexcept {
  orca::JointCommand c;
  const orca::CommandOutcome outcome = link_.make_command(target, now_us, c);
  if (outcome == orca::CommandOutcome::no_state) return {outcome, 0};
  const EncodeResult encoded = framing_.write(c, config_.send_speed_ref, out);
  if (encoded.error != EncodeError::none) return {orca::CommandOutcome::no_state, 0};
  command_ = c;
  if (outcome == orca::CommandOutcome::hold) ++replies_hold_;
  return {outcome, encoded.size};
}

EgmCounters EgmSession::counters() const noexcept {
  const orca::LinkCounters& l = link_.counters();
  EgmCounters c;
  c.wrong_source = l.wrong_source;
  c.not_finite = l.not_finite;
  c.malformed = l.malformed;
  c.stale = l.stale;
  c.seq_jumps = l.seq_jumps;
  c.accepted = l.states_accepted;
  c.sessions = framing_.sessions();
  c.replies = l.commands;
  c.replies_hold = replies_hold_;
  c.commands_limited = l.commands_limited;
  c.targets_invalid = l.targets_invalid;
  c.missed_periods = l.missed_periods;
  c.timeouts = l.timeouts;
  c.bad_faults = l.bad_faults;
  return c;
}

}  // namespace cellguard::egm
