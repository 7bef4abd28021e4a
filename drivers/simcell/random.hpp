#pragma once
// Deterministic random numbers for the simulated cell. std::mt19937_64 itself is specified exactly, but the
// std:: distributions are not: libstdc++, libc++ and MSVC turn the same engine output into different
// numbers. The transforms here use only integer arithmetic, +, - and * on doubles, so a seed gives the same
// sequence with every standard library and libm.

#include <cstdint>

namespace cellguard::simcell {

// SplitMix64 (Steele, Lea, Flood 2014): 64-bit state, full period, passes BigCrush. Small enough to give
// every spot its own stream, so that injecting a fault on one spot leaves the others' noise unchanged.
class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) noexcept : state_(seed) {}

  constexpr std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  // Uniform in [0, 1): the top 53 bits as the mantissa (exact conversion).
  constexpr double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  // Uniform in [lo, hi).
  constexpr double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }

  // Approximately standard normal: Irwin-Hall sum of 12 uniforms minus 6 (mean 0, variance 1, bounded to
  // +-6). No log/sqrt/cos, whose last bits may differ between math libraries.
  constexpr double normal() noexcept {
    double sum = 0.0;
    for (int i = 0; i < 12; ++i) {
      sum += uniform();
    }
    return sum - 6.0;
  }

  // True with the given probability.
  constexpr bool chance(double probability) noexcept { return uniform() < probability; }

 private:
  std::uint64_t state_;
};

// Derives independent seeds for sub-streams (spot i of a cell seeded with s) by one SplitMix64 step of a
// mixed value: nearby (seed, stream) pairs give unrelated streams.
constexpr std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  SplitMix64 mix(seed ^ (stream * 0xD1B54A32D192ED03ull));
  mix.next();
  return mix.next();
}

}  // namespace cellguard::simcell
