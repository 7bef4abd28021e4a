#pragma once

// When to (re)send VERSION and the SAMPLE_DEFs: at session start and then once per second, so a peer that
// lost them (UDP) or restarted its decoder can decode again within a second.

#include <cstdint>

namespace cellguard::orca {

class DefinitionSchedule {
 public:
  static constexpr std::int64_t kDefaultIntervalUs = 1'000'000;

  explicit constexpr DefinitionSchedule(std::int64_t interval_us = kDefaultIntervalUs) noexcept
      : interval_us_(interval_us) {}

  // A new session: the definitions are due at once.
  constexpr void restart() noexcept { sent_ = false; }

  [[nodiscard]] constexpr bool due(std::int64_t now_us) const noexcept {
    return !sent_ || now_us - last_sent_us_ >= interval_us_;
  }

  // Call after VERSION and every SAMPLE_DEF went out.
  constexpr void mark_sent(std::int64_t now_us) noexcept {
    sent_ = true;
    last_sent_us_ = now_us;
  }

 private:
  std::int64_t interval_us_;
  std::int64_t last_sent_us_ = 0;
  bool sent_ = false;
};

}  // namespace cellguard::orca
