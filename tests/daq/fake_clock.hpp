#pragma once
// A CLOCK_MONOTONIC stand-in that moves only when the test says so.

#include <algorithm>
#include <cstdint>

#include "drivers/daq/monotonic_clock.hpp"

namespace cellguard::daq::test {

class FakeClock final : public MonotonicClock {
 public:
  explicit FakeClock(std::int64_t start_ns = 1'000'000'000) : now_(start_ns) {}
  std::int64_t now_ns() noexcept override { return now_; }
  void sleep_until_ns(std::int64_t deadline_ns) noexcept override { now_ = std::max(now_, deadline_ns); }

  void set(std::int64_t now_ns) noexcept { now_ = now_ns; }
  void advance(std::int64_t ns) noexcept { now_ += ns; }

 private:
  std::int64_t now_;
};

}  // namespace cellguard::daq::test
