#include "drivers/egm/framing.hpp"

#include "drivers/orca/sequence.hpp"

namespace cellguard::egm {

EgmFraming::EgmFraming(std::int32_t period_us, double speed_filter_s) noexcept
    : speeds_(static_cast<double>(period_us) * 1e-6, speed_filter_s), period_us_(period_us) {
  hello_.kind = static_cast<std::int32_t>(orca::SessionKind::hello);
  hello_.protocol_version = orca::kProtocolVersion;
  hello_.period_us = period_us_;
  hello_.n_joints = static_cast<std::int32_t>(orca::kJoints);
}

EgmRxVerdict EgmFraming::receive(orca::Endpoint from, std::span<const std::uint8_t> bytes,
                                 std::int64_t now_us, orca::SessionRules& link) noexcept {
  // Strangers are not decoded at all: while a session lives only its peer speaks for the robot.
  if (!link.may_decode(from)) {
    (void)link.on_malformed(from);  // counted as wrong source
    return EgmRxVerdict::dropped_wrong_source;
  }
  last_error_ = codec_.decode_robot(bytes, feedback_);
  if (last_error_ != DecodeError::none) {
    if (last_error_ == DecodeError::not_finite) {
      (void)link.on_not_finite(from);
      return EgmRxVerdict::dropped_not_finite;
    }
    (void)link.on_malformed(from);
    return EgmRxVerdict::dropped_malformed;
  }

  // A session starts with the first EgmRobot, with seqno 0 (the controller started EGM again), and with
  // the first EgmRobot of another port, which may_decode() lets through only once the session timed out.
  // The same peer counting on after a timeout is the same session: its fault stays until the operator's
  // re-arm, as on the ORCA link.
  const bool new_session = link.session_id() == 0 || feedback_.seqno == 0 || !(from == link.peer());
  if (new_session) {
    session_id_ = session_id_ == 0x7FFFFFFF ? 1 : session_id_ + 1;
    hello_.session_id = session_id_;
    if (link.on_session(from, hello_, now_us, hello_reply_) != orca::RxVerdict::session_accepted) {
      return EgmRxVerdict::dropped_wrong_source;  // a new peer while the session of another lives
    }
    speeds_.restart();
    ++sessions_;
  }

  orca::RobotState& state = feedback_.robot;
  state.session_id = session_id_;
  state.qd = speeds_.estimate(state.q, state.seq);
  switch (link.on_robot_state(from, state, now_us)) {
    case orca::RxVerdict::state_accepted:
      speeds_.accept(state.q, state.seq, state.qd);
      latest_ = feedback_;
      return new_session ? EgmRxVerdict::session_started : EgmRxVerdict::accepted;
    case orca::RxVerdict::dropped_stale:
      return EgmRxVerdict::dropped_stale;
    case orca::RxVerdict::dropped_seq_jump:
      return EgmRxVerdict::dropped_seq_jump;
    case orca::RxVerdict::dropped_not_finite:
      return EgmRxVerdict::dropped_not_finite;
    case orca::RxVerdict::dropped_wrong_source:
      return EgmRxVerdict::dropped_wrong_source;
    default:
      return EgmRxVerdict::dropped_malformed;
  }
}

}  // namespace cellguard::egm
