#pragma once

// Reads a LabComm stream (e.g. a log file in memory) packet by packet. Only framing happens here; pass each
// packet to a Decoder for VERSION, SAMPLE_DEF and sample handling.

#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/labcomm/error.hpp"
#include "drivers/labcomm/packet.hpp"

namespace cellguard::labcomm {

class StreamReader {
 public:
  explicit StreamReader(std::span<const std::uint8_t> stream) noexcept : stream_(stream) {}

  // Frames the next packet and returns Error::ok, or:
  //  - Error::end_of_stream when the input ends exactly after the last packet;
  //  - Error::truncated when the input ends inside a packet, as a log whose writer crashed mid-write does;
  //  - a varint error when a header is malformed.
  // The last two are final: without a valid header the next packet boundary is unknown. In every case
  // offset() is the end of the last whole packet, i.e. how much of the input is usable.
  Error next(Packet& out) noexcept;

  [[nodiscard]] std::size_t offset() const noexcept { return offset_; }
  [[nodiscard]] std::size_t packet_count() const noexcept { return packets_; }
  [[nodiscard]] Error status() const noexcept { return status_; }

 private:
  std::span<const std::uint8_t> stream_;
  std::size_t offset_ = 0;
  std::size_t packets_ = 0;
  Error status_ = Error::ok;
};

}  // namespace cellguard::labcomm
