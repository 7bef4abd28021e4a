#include "drivers/orca/daemon_codec.hpp"

namespace cellguard::orca {

DaemonCodec::DaemonCodec()
    : tx_command_(encoder_.add<JointCommand>()),
      tx_session_(encoder_.add<Session>()),
      rx_state_(decoder_.add<RobotState>()),
      rx_session_(decoder_.add<Session>()) {}

RxVerdict DaemonCodec::receive(std::span<const std::uint8_t> datagram, Endpoint from, std::int64_t now_us,
                               SessionRules& link, Session& reply) noexcept {
  // Strangers are not decoded at all, so they cannot teach the decoder sample definitions.
  if (!link.may_decode(from)) return link.on_malformed(from);  // counted as wrong source
  labcomm::Received rx;
  labcomm::Error e = decoder_.read_datagram(datagram, rx);
  if (e == labcomm::Error::ok && rx.kind != labcomm::PacketKind::sample) return link.on_definitions(from);
  if (e == labcomm::Error::ok && rx.is(rx_state_)) {
    e = decoder_.decode(rx, rx_state_, state_scratch_);
    if (e == labcomm::Error::ok) return link.on_robot_state(from, state_scratch_, now_us);
  } else if (e == labcomm::Error::ok && rx.is(rx_session_)) {
    e = decoder_.decode(rx, rx_session_, session_scratch_);
    if (e == labcomm::Error::ok) return link.on_session(from, session_scratch_, now_us, reply);
  } else if (e == labcomm::Error::ok) {
    e = labcomm::Error::wrong_sample;  // a registered sample this side never receives
  }
  last_error_ = e;
  return link.on_malformed(from);
}

labcomm::EncodeResult DaemonCodec::write_version(std::span<std::uint8_t> out) const noexcept {
  return encoder_.write_version(out);
}

labcomm::EncodeResult DaemonCodec::write_sample_def(std::size_t index,
                                                    std::span<std::uint8_t> out) const noexcept {
  return encoder_.write_sample_def(index, out);
}

labcomm::EncodeResult DaemonCodec::write(const JointCommand& command,
                                         std::span<std::uint8_t> out) const noexcept {
  return encoder_.write(tx_command_, command, out);
}

labcomm::EncodeResult DaemonCodec::write(const Session& session, std::span<std::uint8_t> out) const noexcept {
  return encoder_.write(tx_session_, session, out);
}

}  // namespace cellguard::orca
