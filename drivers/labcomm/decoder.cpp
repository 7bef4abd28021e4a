#include "drivers/labcomm/decoder.hpp"

#include <algorithm>

#include "drivers/labcomm/signature.hpp"

namespace cellguard::labcomm {

void Decoder::reset() noexcept {
  peer_to_local_.fill(kUndefined);
  version_seen_ = false;
}

Error Decoder::read_datagram(std::span<const std::uint8_t> datagram, Received& out) noexcept {
  Packet packet;
  if (const Error error = read_packet(datagram, packet); error != Error::ok) return error;
  if (packet.size != datagram.size()) return Error::trailing_bytes;
  return process(packet, out);
}

Error Decoder::process(const Packet& packet, Received& out) noexcept {
  out = Received{};
  out.id = packet.id;
  out.payload = packet.payload;
  if (!version_seen_ && packet.id != kIdVersion) return Error::missing_version;
  switch (packet.id) {
    case kIdVersion:
      out.kind = PacketKind::version;
      return process_version(packet.payload);
    case kIdSampleDef:
      out.kind = PacketKind::sample_def;
      return process_sample_def(packet.payload, out);
    default:
      break;
  }
  // The format lets a decoder skip, by length, every system packet it does not handle.
  if (packet.id < kFirstSampleId) {
    out.kind = PacketKind::skipped;
    return Error::ok;
  }
  out.kind = PacketKind::sample;
  return process_sample(packet.id, out);
}

Error Decoder::process_version(std::span<const std::uint8_t> payload) noexcept {
  Reader r(payload);
  const std::string_view version = r.get_string();
  if (r.error() == Error::truncated || (!r.failed() && r.remaining() != 0)) return Error::length_mismatch;
  if (r.failed()) return r.error();
  if (version != kVersionString && version != kVersionStringShort) {
    // The peer speaks something else now: nothing learnt from it so far can be trusted.
    reset();
    return Error::unsupported_version;
  }
  // A repeated VERSION (senders repeat it periodically) keeps the definitions already learnt.
  version_seen_ = true;
  return Error::ok;
}

Error Decoder::process_sample_def(std::span<const std::uint8_t> payload, Received& out) noexcept {
  Reader r(payload);
  const std::uint32_t id = r.get_varint();
  const std::string_view name = r.get_string();
  // The intentions variant puts a list (count 1, empty key) where the name is: it reads as the name "\0".
  if (!r.failed() && name.size() == 1 && name[0] == '\0') return Error::intentions_variant;
  const std::uint32_t signature_size = r.get_varint();
  const auto signature = r.get_bytes(signature_size);
  if (r.error() == Error::truncated || (!r.failed() && r.remaining() != 0)) return Error::length_mismatch;
  if (r.failed()) return r.error();

  out.defined_id = id;
  out.name = name;
  out.signature = signature;
  if (id < kFirstSampleId) return Error::invalid_sample_id;
  if (id - kFirstSampleId >= kMaxPeerSamples) return Error::sample_id_out_of_range;
  std::int32_t& slot = peer_to_local_[id - kFirstSampleId];
  slot = kUndefined;
  if (validate_signature(signature) != Error::ok) return Error::invalid_signature;

  const auto local = samples_.find(name);
  if (!local) {
    slot = kUnregistered;
    return Error::ok;
  }
  const auto& expected = samples_[*local].signature;
  if (!std::equal(expected.begin(), expected.end(), signature.begin(), signature.end())) {
    return Error::signature_mismatch;
  }
  slot = static_cast<std::int32_t>(*local);
  out.sample_index = static_cast<std::uint32_t>(*local);
  return Error::ok;
}

Error Decoder::process_sample(std::uint32_t id, Received& out) const noexcept {
  if (id - kFirstSampleId >= kMaxPeerSamples) return Error::unknown_sample_id;
  const std::int32_t local = peer_to_local_[id - kFirstSampleId];
  if (local == kUnregistered) return Error::unregistered_sample;
  if (local < 0) return Error::unknown_sample_id;
  out.sample_index = static_cast<std::uint32_t>(local);
  return Error::ok;
}

}  // namespace cellguard::labcomm
