#pragma once

// The protocol half of the link thread: how the controller's datagrams reach the link rules
// (orca::SessionRules, the same for every protocol) and how the answers are written. LinkLoop owns one; the
// ORCA-style link (LabComm) and ABB EGM (protobuf) each implement it. Set-up allocates; after that no call
// allocates, blocks or throws.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "drivers/orca/link_config.hpp"
#include "drivers/orca/session_rules.hpp"

namespace cellguard::runtime {

// Room for any datagram the daemon sends on either protocol.
inline constexpr std::size_t kMaxWireDatagram = 2048;

enum class WireProtocol : std::uint8_t { orca, egm };

struct WireConfig {
  WireProtocol protocol = WireProtocol::orca;
  bool egm_speed_ref = true;          // EGM: add speedRef joints to each EgmSensor
  double egm_speed_filter_s = 0.008;  // EGM: time constant of the joint speed estimate
};

// What one datagram did.
struct WireReceipt {
  orca::RxVerdict verdict = orca::RxVerdict::dropped_malformed;
  bool session_started = false;  // a (re)accepted session: braking and late answers start afresh
  std::size_t reply_size = 0;    // bytes of a message to send at once to link().reply_to(); 0: none
};

class LinkWire {
 public:
  virtual ~LinkWire() = default;

  [[nodiscard]] virtual orca::SessionRules& link() noexcept = 0;

  // One datagram (empty: it was cut), decoded and given to the link. A message to send at once (ORCA's
  // answer to a hello) is written to `reply`. A state that starts a session (EGM) is both: verdict
  // state_accepted and session_started.
  virtual WireReceipt receive(std::span<const std::uint8_t> datagram, orca::Endpoint from,
                              std::int64_t now_us, std::span<std::uint8_t> reply) noexcept = 0;

  // The datagram carrying `command`; 0 when it could not be written.
  virtual std::size_t write_command(const orca::JointCommand& command,
                                    std::span<std::uint8_t> out) noexcept = 0;

  // The protocol's descriptions of its messages, sent after a session starts and then periodically while
  // link().definitions_due() (ORCA: VERSION and the SAMPLE_DEFs; EGM has none).
  [[nodiscard]] virtual std::size_t definition_count() const noexcept { return 0; }
  virtual std::size_t write_definition(std::size_t /*index*/, std::span<std::uint8_t> /*out*/) noexcept {
    return 0;
  }

  // The goodbye at shutdown, 0 when the protocol has none (EGM: the controller ends its session itself
  // after \CommTimeout).
  virtual std::size_t write_bye(std::span<std::uint8_t> /*out*/) noexcept { return 0; }
};

// Throws std::invalid_argument on a bad link configuration.
[[nodiscard]] std::unique_ptr<LinkWire> make_link_wire(const WireConfig& wire, const orca::LinkConfig& link);

}  // namespace cellguard::runtime
