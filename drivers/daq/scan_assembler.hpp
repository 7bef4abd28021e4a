#pragma once
// Scan alignment: read() on the Comedi device returns any number of bytes, not whole scans (a read can end
// inside a sample). The assembler keeps the bytes and hands out whole scans only; the partial tail stays
// for the next read to complete.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/daq/scan.hpp"

namespace cellguard::daq {

class ScanAssembler {
 public:
  // Room for this many scans of the largest layout (32 channels of 32-bit samples): a backlog read at once.
  static constexpr std::size_t kCapacityScans = 16;
  static constexpr std::size_t kCapacityBytes = kCapacityScans * kMaxChannels * 4;

  ScanAssembler() = default;
  // sample_bytes is 2 (sampl_t) or 4 (lsampl_t); channels 1..kMaxChannels. Clears the buffer.
  void configure(std::size_t channels, std::size_t sample_bytes) noexcept;

  std::size_t scan_bytes() const noexcept { return channels_ * sample_bytes_; }
  std::size_t buffered_bytes() const noexcept { return end_ - begin_; }
  bool has_scan() const noexcept { return buffered_bytes() >= scan_bytes(); }
  // True when the buffered bytes end inside a scan.
  bool has_partial_scan() const noexcept { return buffered_bytes() % scan_bytes() != 0; }

  // Free space for the next read(); moves a partial tail to the front first. Not empty while !has_scan().
  std::span<std::byte> writable() noexcept;
  // Records that n bytes were written into writable().
  void commit(std::size_t n) noexcept;

  // Takes the oldest whole scan, one sample per channel, widened to 32 bits. Requires has_scan().
  void pop_scan(std::span<std::uint32_t> samples) noexcept;

  // Drops everything buffered (after an overrun the tail is not part of the next command's data).
  void clear() noexcept { begin_ = end_ = 0; }

 private:
  std::array<std::byte, kCapacityBytes> buffer_{};
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  std::size_t channels_ = 1;
  std::size_t sample_bytes_ = 2;
};

}  // namespace cellguard::daq
