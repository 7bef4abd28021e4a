#pragma once

// Encoder side of a LabComm stream: numbers the samples it was set up with (0x40, 0x41, ... in order of
// add()) and writes VERSION, SAMPLE_DEF and sample packets into caller buffers. After set-up every method
// is const, allocation-free and safe to call from several threads.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "drivers/labcomm/sample_table.hpp"
#include "drivers/labcomm/value_codec.hpp"
#include "drivers/labcomm/wire.hpp"

namespace cellguard::labcomm {

// A sample this encoder sends; `id` is its id on the wire.
template <class T>
struct OutgoingSample {
  std::uint32_t id = 0;
};

class Encoder {
 public:
  // The largest sample id this encoder hands out is kFirstSampleId + kMaxSamples - 1.
  static constexpr std::size_t kMaxSamples = 256;

  // Registers T under `name` (set-up only; throws std::invalid_argument on a duplicate name).
  template <class T>
  OutgoingSample<T> add(std::string_view name) {
    const std::size_t index = samples_.add(name, signature_of<T>(), kMaxSamples);
    return {static_cast<std::uint32_t>(kFirstSampleId + index)};
  }
  // Registers T under T::labcomm_name.
  template <class T>
  requires requires { std::string_view{T::labcomm_name}; }
  OutgoingSample<T> add() { return add<T>(T::labcomm_name); }

  [[nodiscard]] std::size_t sample_count() const noexcept { return samples_.size(); }
  [[nodiscard]] const SampleInfo& sample(std::size_t index) const noexcept { return samples_[index]; }

  // VERSION with kVersionString.
  EncodeResult write_version(std::span<std::uint8_t> out) const noexcept;

  // SAMPLE_DEF of the index-th registered sample (index = id - kFirstSampleId).
  EncodeResult write_sample_def(std::size_t index, std::span<std::uint8_t> out) const noexcept;
  template <class T>
  EncodeResult write_sample_def(OutgoingSample<T> sample, std::span<std::uint8_t> out) const noexcept {
    return write_sample_def(sample.id - kFirstSampleId, out);
  }

  // VERSION followed by every SAMPLE_DEF: the start of a stream such as a log file. (Over UDP each packet
  // needs its own datagram: use write_version and write_sample_def instead.)
  EncodeResult write_preamble(std::span<std::uint8_t> out) const noexcept;

  // One sample packet.
  template <class T>
  EncodeResult write(OutgoingSample<T> sample, const T& value, std::span<std::uint8_t> out) const noexcept {
    return encode_packet(sample.id, value, out);
  }

 private:
  SampleTable samples_;
};

}  // namespace cellguard::labcomm
