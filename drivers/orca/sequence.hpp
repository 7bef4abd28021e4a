#pragma once

// Sequence numbers are 32-bit counters that wrap: INT32_MAX is followed by INT32_MIN. Comparing them as
// plain integers would drop every datagram after the wrap, so "newer" means "ahead by less than half the
// number space" (serial number arithmetic, RFC 1982).

#include <cstdint>

namespace cellguard::orca {

// Signed distance from `from` to `to`, modulo 2^32.
[[nodiscard]] constexpr std::int32_t seq_distance(std::int32_t from, std::int32_t to) noexcept {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(to) - static_cast<std::uint32_t>(from));
}

// True if `candidate` comes after `reference`.
[[nodiscard]] constexpr bool seq_newer(std::int32_t candidate, std::int32_t reference) noexcept {
  return seq_distance(reference, candidate) > 0;
}

// The number after `seq`, wrapping without signed overflow.
[[nodiscard]] constexpr std::int32_t seq_next(std::int32_t seq) noexcept {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(seq) + 1U);
}

}  // namespace cellguard::orca
