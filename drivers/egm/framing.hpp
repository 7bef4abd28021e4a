#pragma once

// EGM datagrams onto the link rules. EGM has no session messages: the first EgmRobot, one with seqno 0, and
// one from a new port after the session timed out start a session. EgmFraming turns each into the hello that
// orca::SessionRules expects (with a session id of its own counting), then hands the state over, so that one
// state machine decides for both protocols: sessions and peer pinning, stale and forged sequence numbers,
// bad datagrams in a row, timeouts, commanding, braking stops and the operator's re-arm
// (docs/protocol.md). EgmRobot carries no joint speeds: they are estimated from the positions.
//
// No sockets, no clock; after construction nothing allocates.

#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/egm/codec.hpp"
#include "drivers/egm/joint_speed_estimator.hpp"
#include "drivers/orca/session_rules.hpp"

namespace cellguard::egm {

// What became of one datagram.
enum class EgmRxVerdict : std::uint8_t {
  accepted,         // answer it now
  session_started,  // seqno 0, the first packet, or the first after a timeout: accepted, bumpless restart
  dropped_wrong_source,
  dropped_malformed,   // too large, unparseable, header or joints missing
  dropped_not_finite,  // NaN or Inf
  dropped_stale,       // seqno not newer than the latest of the session (duplicate, reordered)
  dropped_seq_jump,    // seqno further ahead than the controller's clock can have counted
};

class EgmFraming {
 public:
  // speed_filter_s: time constant of the joint speed estimate's low-pass filter.
  EgmFraming(std::int32_t period_us, double speed_filter_s) noexcept;

  // One datagram with its source, decoded and given to `link`.
  EgmRxVerdict receive(orca::Endpoint from, std::span<const std::uint8_t> bytes, std::int64_t now_us,
                       orca::SessionRules& link) noexcept;

  // The EgmSensor carrying `command` (planned joints, and speedRef joints when `with_speed_ref`).
  EncodeResult write(const orca::JointCommand& command, bool with_speed_ref,
                     std::span<std::uint8_t> out) noexcept {
    return codec_.encode_sensor(command, with_speed_ref, out);
  }

  // The latest accepted EgmRobot, its joint speeds estimated.
  [[nodiscard]] const EgmFeedback& latest() const noexcept { return latest_; }
  [[nodiscard]] DecodeError last_decode_error() const noexcept { return last_error_; }
  [[nodiscard]] std::uint64_t sessions() const noexcept { return sessions_; }

 private:
  EgmCodec codec_;
  JointSpeedEstimator speeds_;
  std::int32_t period_us_;
  std::int32_t session_id_ = 0;  // the last one handed to the link; never 0 once a session started
  EgmFeedback feedback_;         // scratch: the datagram being decoded
  EgmFeedback latest_;
  orca::Session hello_{};
  orca::Session hello_reply_{};
  DecodeError last_error_ = DecodeError::none;
  std::uint64_t sessions_ = 0;
};

}  // namespace cellguard::egm
