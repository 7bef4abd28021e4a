#pragma once

// The daemon's LabComm endpoints for the ORCA link: decodes robot_state and session from the controller,
// encodes joint_command and session for it, and hands each received datagram to an SessionRules. Set-up
// allocates; receive() and the writers do not.

#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/labcomm/labcomm.hpp"
#include "drivers/orca/samples.hpp"
#include "drivers/orca/session_rules.hpp"

namespace cellguard::orca {

class DaemonCodec {
 public:
  // Room for any packet either side of the link sends.
  static constexpr std::size_t kMaxDatagram = labcomm::max_packet_size<Session>() >
                                                      labcomm::max_packet_size<RobotState>()
                                                  ? labcomm::max_packet_size<Session>()
                                                  : labcomm::max_packet_size<RobotState>();

  DaemonCodec();

  // Decodes one datagram from `from` and passes it to `link`. Datagrams from other sources are not decoded
  // at all, so they cannot teach the decoder sample definitions. `reply` as for SessionRules::on_session.
  RxVerdict receive(std::span<const std::uint8_t> datagram, Endpoint from, std::int64_t now_us,
                    SessionRules& link, Session& reply) noexcept;

  labcomm::EncodeResult write_version(std::span<std::uint8_t> out) const noexcept;
  // The daemon sends two samples: index 0 joint_command, 1 session.
  [[nodiscard]] static constexpr std::size_t definition_count() noexcept { return 2; }
  labcomm::EncodeResult write_sample_def(std::size_t index, std::span<std::uint8_t> out) const noexcept;
  labcomm::EncodeResult write(const JointCommand& command, std::span<std::uint8_t> out) const noexcept;
  labcomm::EncodeResult write(const Session& session, std::span<std::uint8_t> out) const noexcept;

  // The error of the last datagram that failed to decode, for diagnostics.
  [[nodiscard]] labcomm::Error last_error() const noexcept { return last_error_; }

 private:
  labcomm::Encoder encoder_;
  labcomm::OutgoingSample<JointCommand> tx_command_;
  labcomm::OutgoingSample<Session> tx_session_;
  labcomm::Decoder decoder_;
  labcomm::IncomingSample<RobotState> rx_state_;
  labcomm::IncomingSample<Session> rx_session_;
  RobotState state_scratch_;
  Session session_scratch_;
  labcomm::Error last_error_ = labcomm::Error::ok;
};

}  // namespace cellguard::orca
