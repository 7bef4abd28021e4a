#pragma once

// Byte-level primitives of LabComm2014: varints ("packed32", most significant group first) and big-endian
// fixed-width values, read from and written to caller-provided buffers with bounds checks on every access.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>

#include "drivers/labcomm/error.hpp"

namespace cellguard::labcomm {

// System packet ids (below kFirstSampleId); user samples are numbered from kFirstSampleId upwards.
inline constexpr std::uint32_t kIdVersion = 0x01;
inline constexpr std::uint32_t kIdSampleDef = 0x02;
inline constexpr std::uint32_t kIdSampleRef = 0x03;
inline constexpr std::uint32_t kIdTypeDef = 0x04;
inline constexpr std::uint32_t kIdTypeBinding = 0x05;
inline constexpr std::uint32_t kIdPragma = 0x3f;
inline constexpr std::uint32_t kFirstSampleId = 0x40;

// Type codes used in signatures.
inline constexpr std::uint32_t kTypeArray = 0x10;
inline constexpr std::uint32_t kTypeStruct = 0x11;
inline constexpr std::uint32_t kTypeBoolean = 0x20;
inline constexpr std::uint32_t kTypeByte = 0x21;
inline constexpr std::uint32_t kTypeShort = 0x22;
inline constexpr std::uint32_t kTypeInt = 0x23;
inline constexpr std::uint32_t kTypeLong = 0x24;
inline constexpr std::uint32_t kTypeFloat = 0x25;
inline constexpr std::uint32_t kTypeDouble = 0x26;
inline constexpr std::uint32_t kTypeString = 0x27;
inline constexpr std::uint32_t kTypeSampleRef = 0x28;

// The version this encoder sends, and the older spelling with the same layout that decoders accept.
inline constexpr std::string_view kVersionString = "LabComm2014.v1";
inline constexpr std::string_view kVersionStringShort = "LabComm2014";

inline constexpr std::size_t kMaxVarintBytes = 5;

// Result of an encode: the number of bytes written, or why nothing usable was written.
struct EncodeResult {
  Error error = Error::ok;
  std::size_t size = 0;
  [[nodiscard]] constexpr bool ok() const noexcept { return error == Error::ok; }
};

constexpr std::size_t varint_size(std::uint32_t value) noexcept {
  std::size_t n = 1;
  while (value >>= 7) ++n;
  return n;
}

// Writes into a fixed buffer. The first overflow sets a sticky error and every later write is ignored, so
// callers write a whole packet and check once at the end.
class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) noexcept : out_(out) {}

  void put_u8(std::uint8_t value) noexcept {
    if (reserve(1)) out_[pos_++] = value;
  }
  void put_be16(std::uint16_t value) noexcept { put_be(value, 2); }
  void put_be32(std::uint32_t value) noexcept { put_be(value, 4); }
  void put_be64(std::uint64_t value) noexcept { put_be(value, 8); }

  void put_varint(std::uint32_t value) noexcept {
    const std::size_t n = varint_size(value);
    if (!reserve(n)) return;
    for (std::size_t i = n; i-- > 0;) {
      const auto group = static_cast<std::uint8_t>((value >> (7 * i)) & 0x7fU);
      out_[pos_++] = static_cast<std::uint8_t>(i > 0 ? (group | 0x80U) : group);
    }
  }

  void put_bytes(std::span<const std::uint8_t> bytes) noexcept {
    if (!reserve(bytes.size()) || bytes.empty()) return;
    std::memcpy(out_.data() + pos_, bytes.data(), bytes.size());
    pos_ += bytes.size();
  }

  // A LabComm string: varint byte count, then the bytes.
  void put_string(std::string_view text) noexcept {
    if (text.size() > UINT32_MAX) {
      fail(Error::capacity_exceeded);
      return;
    }
    put_varint(static_cast<std::uint32_t>(text.size()));
    put_bytes({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
  }

  void fail(Error error) noexcept {
    if (error_ == Error::ok) error_ = error;
  }

  [[nodiscard]] std::size_t size() const noexcept { return pos_; }
  [[nodiscard]] Error error() const noexcept { return error_; }
  [[nodiscard]] bool failed() const noexcept { return error_ != Error::ok; }

 private:
  bool reserve(std::size_t n) noexcept {
    if (error_ != Error::ok) return false;
    if (out_.size() - pos_ < n) {
      error_ = Error::buffer_too_small;
      return false;
    }
    return true;
  }

  void put_be(std::uint64_t value, std::size_t n) noexcept {
    if (!reserve(n)) return;
    for (std::size_t i = n; i-- > 0;) out_[pos_++] = static_cast<std::uint8_t>(value >> (8 * i));
  }

  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
  Error error_ = Error::ok;
};

// Reads from a byte span. Running past the end sets the sticky error Error::truncated; reads after an error
// return zeros and empty spans, so decoders can run to the end and check once.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) noexcept : in_(in) {}

  std::uint8_t get_u8() noexcept { return reserve(1) ? in_[pos_++] : std::uint8_t{0}; }
  std::uint16_t get_be16() noexcept { return static_cast<std::uint16_t>(get_be(2)); }
  std::uint32_t get_be32() noexcept { return static_cast<std::uint32_t>(get_be(4)); }
  std::uint64_t get_be64() noexcept { return get_be(8); }

  std::uint32_t get_varint() noexcept {
    if (error_ != Error::ok) return 0;
    std::uint64_t value = 0;
    for (std::size_t i = 0;; ++i) {
      if (i == kMaxVarintBytes) {
        fail(Error::varint_too_long);
        return 0;
      }
      if (pos_ == in_.size()) {
        fail(Error::truncated);
        return 0;
      }
      const std::uint8_t byte = in_[pos_++];
      value = (value << 7) | (byte & 0x7fU);
      if ((byte & 0x80U) == 0) break;
    }
    if (value > UINT32_MAX) {
      fail(Error::varint_overflow);
      return 0;
    }
    return static_cast<std::uint32_t>(value);
  }

  std::span<const std::uint8_t> get_bytes(std::size_t n) noexcept {
    if (!reserve(n)) return {};
    const auto bytes = in_.subspan(pos_, n);
    pos_ += n;
    return bytes;
  }

  // A LabComm string as a view into the input.
  std::string_view get_string() noexcept {
    const std::uint32_t n = get_varint();
    const auto bytes = get_bytes(n);
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
  }

  void skip(std::size_t n) noexcept { (void)get_bytes(n); }

  void fail(Error error) noexcept {
    if (error_ == Error::ok) error_ = error;
  }

  [[nodiscard]] std::size_t position() const noexcept { return pos_; }
  [[nodiscard]] std::size_t remaining() const noexcept { return in_.size() - pos_; }
  [[nodiscard]] std::span<const std::uint8_t> rest() const noexcept { return in_.subspan(pos_); }
  [[nodiscard]] Error error() const noexcept { return error_; }
  [[nodiscard]] bool failed() const noexcept { return error_ != Error::ok; }

 private:
  bool reserve(std::size_t n) noexcept {
    if (error_ != Error::ok) return false;
    if (in_.size() - pos_ < n) {
      error_ = Error::truncated;
      return false;
    }
    return true;
  }

  std::uint64_t get_be(std::size_t n) noexcept {
    if (!reserve(n)) return 0;
    std::uint64_t value = 0;
    for (std::size_t i = 0; i < n; ++i) value = (value << 8) | in_[pos_++];
    return value;
  }

  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  Error error_ = Error::ok;
};

}  // namespace cellguard::labcomm
