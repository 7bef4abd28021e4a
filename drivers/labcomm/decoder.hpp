#pragma once

// Decoder side of one LabComm stream (one peer, or one log file). It must see VERSION first, learns the
// peer's sample ids from SAMPLE_DEF packets, and decodes only samples whose definition matched a sample it
// was set up with, by name and signature byte for byte. After set-up nothing allocates.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "drivers/labcomm/error.hpp"
#include "drivers/labcomm/packet.hpp"
#include "drivers/labcomm/sample_table.hpp"
#include "drivers/labcomm/value_codec.hpp"
#include "drivers/labcomm/wire.hpp"

namespace cellguard::labcomm {

// A sample this decoder accepts; `index` is its registration order, not a wire id (the peer picks those).
template <class T>
struct IncomingSample {
  std::uint32_t index = 0;
};

enum class PacketKind : std::uint8_t {
  version,     // VERSION, accepted
  sample_def,  // SAMPLE_DEF, accepted (for a registered sample or one this decoder ignores)
  sample,      // a sample of a registered type, ready for decode()
  skipped,     // a system packet that needs no handling (SAMPLE_REF, TYPE_DEF, TYPE_BINDING, PRAGMA, ...)
};

inline constexpr std::uint32_t kNoSample = UINT32_MAX;

// What one packet was. Views (payload, name, signature) point into the input bytes.
struct Received {
  PacketKind kind = PacketKind::skipped;
  std::uint32_t id = 0;  // the packet's id
  std::span<const std::uint8_t> payload;

  // For PacketKind::sample, and for a sample_def of a registered sample: the registered sample's index.
  std::uint32_t sample_index = kNoSample;

  // For PacketKind::sample_def: the definition.
  std::uint32_t defined_id = 0;
  std::string_view name;
  std::span<const std::uint8_t> signature;

  template <class T>
  [[nodiscard]] bool is(IncomingSample<T> sample) const noexcept {
    return kind == PacketKind::sample && sample_index == sample.index;
  }
};

class Decoder {
 public:
  // Peer sample ids kFirstSampleId .. kFirstSampleId + kMaxPeerSamples - 1 can be tracked.
  static constexpr std::size_t kMaxPeerSamples = 256;
  static constexpr std::size_t kMaxSamples = 256;

  Decoder() noexcept { reset(); }

  // Registers T under `name` (set-up only; throws std::invalid_argument on a duplicate name).
  template <class T>
  IncomingSample<T> add(std::string_view name) {
    return {static_cast<std::uint32_t>(samples_.add(name, signature_of<T>(), kMaxSamples))};
  }
  // Registers T under T::labcomm_name.
  template <class T>
  requires requires { std::string_view{T::labcomm_name}; }
  IncomingSample<T> add() { return add<T>(T::labcomm_name); }

  // Forgets the VERSION and every SAMPLE_DEF seen, keeping the registered samples: for a new peer session
  // or a new file.
  void reset() noexcept;

  // Handles one framed packet (from StreamReader or read_packet). Errors leave the decoder usable: the
  // next packet is handled on its own. A SAMPLE_DEF that is rejected forgets that id; a VERSION with
  // another version resets the decoder.
  Error process(const Packet& packet, Received& out) noexcept;

  // A datagram must hold exactly one packet.
  Error read_datagram(std::span<const std::uint8_t> datagram, Received& out) noexcept;

  // Decodes a received sample into `out`. Error::wrong_sample if `received` holds another sample; value
  // errors as decode_value reports them.
  template <class T>
  Error decode(const Received& received, IncomingSample<T> sample, T& out) const noexcept {
    if (!received.is(sample)) return Error::wrong_sample;
    return decode_value(received.payload, out);
  }

  [[nodiscard]] bool version_seen() const noexcept { return version_seen_; }
  [[nodiscard]] std::size_t sample_count() const noexcept { return samples_.size(); }
  [[nodiscard]] const SampleInfo& sample(std::size_t index) const noexcept { return samples_[index]; }

 private:
  // peer_to_local_ entries: a registered index, or one of these.
  static constexpr std::int32_t kUndefined = -1;     // no accepted SAMPLE_DEF for this id
  static constexpr std::int32_t kUnregistered = -2;  // defined by the peer, not registered here

  Error process_version(std::span<const std::uint8_t> payload) noexcept;
  Error process_sample_def(std::span<const std::uint8_t> payload, Received& out) noexcept;
  Error process_sample(std::uint32_t id, Received& out) const noexcept;

  SampleTable samples_;
  std::array<std::int32_t, kMaxPeerSamples> peer_to_local_{};
  bool version_seen_ = false;
};

}  // namespace cellguard::labcomm
