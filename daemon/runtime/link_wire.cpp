#include "daemon/runtime/link_wire.hpp"

#include "drivers/egm/framing.hpp"
#include "drivers/orca/daemon_codec.hpp"

namespace cellguard::runtime {
namespace {

static_assert(orca::DaemonCodec::kMaxDatagram <= kMaxWireDatagram);

std::size_t size_of(labcomm::EncodeResult encoded) noexcept { return encoded.ok() ? encoded.size : 0; }

orca::RxVerdict to_rx_verdict(egm::EgmRxVerdict verdict) noexcept {
  switch (verdict) {
    case egm::EgmRxVerdict::accepted:
    case egm::EgmRxVerdict::session_started:
      return orca::RxVerdict::state_accepted;
    case egm::EgmRxVerdict::dropped_wrong_source:
      return orca::RxVerdict::dropped_wrong_source;
    case egm::EgmRxVerdict::dropped_not_finite:
      return orca::RxVerdict::dropped_not_finite;
    case egm::EgmRxVerdict::dropped_stale:
      return orca::RxVerdict::dropped_stale;
    case egm::EgmRxVerdict::dropped_seq_jump:
      return orca::RxVerdict::dropped_seq_jump;
    case egm::EgmRxVerdict::dropped_malformed:
      break;
  }
  return orca::RxVerdict::dropped_malformed;
}

// The ORCA-style link: LabComm samples, hello / accept / bye, periodic definitions.
class OrcaWire final : public LinkWire {
 public:
  explicit OrcaWire(const orca::LinkConfig& config) : link_(config), period_us_(config.period_us) {}

  orca::SessionRules& link() noexcept override { return link_; }

  WireReceipt receive(std::span<const std::uint8_t> datagram, orca::Endpoint from, std::int64_t now_us,
                      std::span<std::uint8_t> reply) noexcept override {
    WireReceipt r;
    r.verdict = codec_.receive(datagram, from, now_us, link_, session_reply_);
    r.session_started = r.verdict == orca::RxVerdict::session_accepted;
    if (r.session_started || r.verdict == orca::RxVerdict::session_rejected) {
      r.reply_size = size_of(codec_.write(session_reply_, reply));
    }
    return r;
  }

  std::size_t write_command(const orca::JointCommand& command,
                            std::span<std::uint8_t> out) noexcept override {
    return size_of(codec_.write(command, out));
  }

  std::size_t definition_count() const noexcept override { return 1 + orca::DaemonCodec::definition_count(); }
  std::size_t write_definition(std::size_t index, std::span<std::uint8_t> out) noexcept override {
    return size_of(index == 0 ? codec_.write_version(out) : codec_.write_sample_def(index - 1, out));
  }

  std::size_t write_bye(std::span<std::uint8_t> out) noexcept override {
    orca::Session bye;
    bye.kind = static_cast<std::int32_t>(orca::SessionKind::bye);
    bye.session_id = link_.session_id();
    bye.protocol_version = orca::kProtocolVersion;
    bye.period_us = period_us_;
    bye.n_joints = static_cast<std::int32_t>(orca::kJoints);
    (void)bye.text.assign("daemon shutting down");
    return size_of(codec_.write(bye, out));
  }

 private:
  orca::SessionRules link_;
  orca::DaemonCodec codec_;
  orca::Session session_reply_{};
  std::int32_t period_us_;
};

// ABB EGM: EgmRobot in, one EgmSensor out per EgmRobot; sessions follow the controller's seqno.
class EgmWire final : public LinkWire {
 public:
  EgmWire(const WireConfig& wire, const orca::LinkConfig& config)
      : link_(config), framing_(config.period_us, wire.egm_speed_filter_s), speed_ref_(wire.egm_speed_ref) {}

  orca::SessionRules& link() noexcept override { return link_; }

  WireReceipt receive(std::span<const std::uint8_t> datagram, orca::Endpoint from, std::int64_t now_us,
                      std::span<std::uint8_t> /*reply*/) noexcept override {
    WireReceipt r;
    const egm::EgmRxVerdict verdict = framing_.receive(from, datagram, now_us, link_);
    r.session_started = verdict == egm::EgmRxVerdict::session_started;
    r.verdict = to_rx_verdict(verdict);
    return r;
  }

  std::size_t write_command(const orca::JointCommand& command,
                            std::span<std::uint8_t> out) noexcept override {
    const egm::EncodeResult encoded = framing_.write(command, speed_ref_, out);
    return encoded.error == egm::EncodeError::none ? encoded.size : 0;
  }

 private:
  orca::SessionRules link_;
  egm::EgmFraming framing_;
  bool speed_ref_;
};

}  // namespace

std::unique_ptr<LinkWire> make_link_wire(const WireConfig& wire, const orca::LinkConfig& link) {
  if (wire.protocol == WireProtocol::egm) {
    orca::LinkConfig egm_link = link;
    egm_link.quality.needs_round_trip = false;  // EGM acknowledges nothing
    return std::make_unique<EgmWire>(wire, egm_link);
  }
  return std::make_unique<OrcaWire>(link);
}

}  // namespace cellguard::runtime
