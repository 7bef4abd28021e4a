#pragma once

// Packet framing: <id: varint> <length: varint> <payload: length bytes>.

#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/labcomm/error.hpp"
#include "drivers/labcomm/wire.hpp"

namespace cellguard::labcomm {

// One framed packet; `payload` views the input it was read from.
struct Packet {
  std::uint32_t id = 0;
  std::span<const std::uint8_t> payload;
  std::size_t size = 0;  // header plus payload bytes
};

// Frames the packet at the start of `bytes` (more bytes may follow it). Error::truncated if `bytes` ends
// inside the header or the payload; varint errors as they come.
Error read_packet(std::span<const std::uint8_t> bytes, Packet& out) noexcept;

// Writes <id> <length> <payload> into out.
EncodeResult write_packet(std::uint32_t id, std::span<const std::uint8_t> payload,
                          std::span<std::uint8_t> out) noexcept;

}  // namespace cellguard::labcomm
