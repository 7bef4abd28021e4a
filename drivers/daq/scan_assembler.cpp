#include "drivers/daq/scan_assembler.hpp"

#include <algorithm>
#include <cstring>

namespace cellguard::daq {

void ScanAssembler::configure(std::size_t channels, std::size_t sample_bytes) noexcept {
  channels_ = std::clamp<std::size_t>(channels, 1, kMaxChannels);
  sample_bytes_ = sample_bytes == 4 ? 4 : 2;
  clear();
}

std::span<std::byte> ScanAssembler::writable() noexcept {
  if (begin_ > 0) {
    const std::size_t kept = end_ - begin_;
    std::memmove(buffer_.data(), buffer_.data() + begin_, kept);
    begin_ = 0;
    end_ = kept;
  }
  // Whole scans are taken before reading more, so at most one partial scan is kept. Asking for a whole
  // number of scans keeps the reads aligned whenever the driver holds whole scans (it wakes us per scan).
  const std::size_t aligned_end = buffer_.size() / scan_bytes() * scan_bytes();
  const std::size_t limit = aligned_end > end_ ? aligned_end : buffer_.size();
  return {buffer_.data() + end_, limit - end_};
}

void ScanAssembler::commit(std::size_t n) noexcept { end_ = std::min(end_ + n, buffer_.size()); }

void ScanAssembler::pop_scan(std::span<std::uint32_t> samples) noexcept {
  const std::byte* p = buffer_.data() + begin_;
  const std::size_t n = std::min(samples.size(), channels_);
  // Samples are in the host's byte order (the kernel writes sampl_t / lsampl_t arrays).
  for (std::size_t i = 0; i < n; ++i) {
    if (sample_bytes_ == 2) {
      std::uint16_t v = 0;
      std::memcpy(&v, p + i * 2, 2);
      samples[i] = v;
    } else {
      std::uint32_t v = 0;
      std::memcpy(&v, p + i * 4, 4);
      samples[i] = v;
    }
  }
  begin_ += scan_bytes();
}

}  // namespace cellguard::daq
