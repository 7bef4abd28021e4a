#include "drivers/labcomm/packet.hpp"

namespace cellguard::labcomm {

Error read_packet(std::span<const std::uint8_t> bytes, Packet& out) noexcept {
  Reader r(bytes);
  const std::uint32_t id = r.get_varint();
  const std::uint32_t length = r.get_varint();
  const auto payload = r.get_bytes(length);
  if (r.failed()) return r.error();
  out = Packet{id, payload, r.position()};
  return Error::ok;
}

EncodeResult write_packet(std::uint32_t id, std::span<const std::uint8_t> payload,
                          std::span<std::uint8_t> out) noexcept {
  if (payload.size() > UINT32_MAX) return {Error::capacity_exceeded, 0};
  Writer w(out);
  w.put_varint(id);
  w.put_varint(static_cast<std::uint32_t>(payload.size()));
  w.put_bytes(payload);
  if (w.failed()) return {w.error(), 0};
  return {Error::ok, w.size()};
}

}  // namespace cellguard::labcomm
