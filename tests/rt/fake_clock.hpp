#pragma once
// A CLOCK_MONOTONIC stand-in that moves only when the test says so; a sleep lands on its deadline plus
// a configurable wake-up latency.

#include <algorithm>
#include <cstdint>

#include "daemon/rt/monotonic_clock.hpp"

namespace cellguard::rt::test {

class FakeClock final : public MonotonicClock {
 public:
  explicit FakeClock(std::int64_t start_ns = 1'000'000'000) : now_(start_ns) {}
  std::int64_t now_ns() noexcept override { return now_; }
  void sleep_until_ns(std::int64_t deadline_ns) noexcept override {
    ++sleeps_;
    now_ = std::max(now_, deadline_ns) + wake_latency_ns_;
  }

  void advance(std::int64_t ns) noexcept { now_ += ns; }
  void set_wake_latency(std::int64_t ns) noexcept { wake_latency_ns_ = ns; }
  [[nodiscard]] int sleeps() const noexcept { return sleeps_; }

 private:
  std::int64_t now_;
  std::int64_t wake_latency_ns_ = 0;
  int sleeps_ = 0;
};

}  // namespace cellguard::rt::test
