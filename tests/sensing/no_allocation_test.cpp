// The per-scan processing must not allocate after construction (counted by tests/support/allocation_counter).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#include "drivers/sensing/adc.hpp"
#include "drivers/sensing/nominal_curve.hpp"
#include "drivers/sensing/spot_processor.hpp"
#include "tests/sensing/sharp_signal.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::sensing {
namespace {

using CountAllocations = cellguard::testing::AllocationCounter;

TEST(SensingNoAllocation, CounterSeesAnAllocation) {
  // Proves the replacement is in effect, so the zero below means something.
  long seen = 0;
  {
    CountAllocations guard;
    // volatile: the compiler may not elide an allocation whose pointer escapes.
    std::vector<int>* volatile p = new std::vector<int>(100);
    delete p;
    seen = guard.count();
  }
  EXPECT_GE(seen, 2);
}

TEST(SensingNoAllocation, ProcessingScansDoesNotAllocate) {
  constexpr std::size_t kSpots = 20;
  SensingConfig config;
  config.spot_count = kSpots;
  const std::vector<CalibrationTable> tables(kSpots, nominal_table());
  auto processor = std::make_unique<SpotProcessor>(config, tables);

  std::vector<testing::SharpSignal> signals;
  for (std::size_t i = 0; i < kSpots; ++i) {
    signals.emplace_back(0.030 + 0.001 * static_cast<double>(i), 0.002, static_cast<std::uint32_t>(i + 1),
                         0.001 * static_cast<double>(i));
  }
  std::array<std::uint16_t, kSpots> counts{};
  std::array<double, kSpots> volts{};
  std::array<int, 4> statuses{};
  constexpr double targets[] = {0.05, 0.30, 0.60, 0.82, 1.05, 1.55, 2.00, 2.70, 3.90, 1.24};

  long seen = 0;
  {
    CountAllocations guard;
    std::uint64_t scan = 0;
    for (int n = 0; n < 20000; ++n) {
      const double t = 0.004 * static_cast<double>(n);
      for (std::size_t i = 0; i < kSpots; ++i) {
        signals[i].set_target(targets[(static_cast<std::size_t>(n) / (50 + i) + i) % std::size(targets)]);
        volts[i] = signals[i].sample(t);
        if (i == 3 && n % 997 == 0) {
          volts[i] = std::numeric_limits<double>::quiet_NaN();
        }
        counts[i] = static_cast<std::uint16_t>(std::clamp(volts[i] / 5.0 * 4095.0, 0.0, 4095.0));
      }
      if (n >= 3000 && n < 3400) {  // spot 7 stuck for 1.6 s
        counts[7] = 1016;
        volts[7] = counts_to_volts(1016, config.adc);
      }
      const SensingFrame& frame =
          n % 2 == 0 ? processor->process_counts(scan, t, counts) : processor->process_volts(scan, t, volts);
      for (std::size_t i = 0; i < kSpots; ++i) {
        ++statuses[static_cast<std::size_t>(frame.spots[i].status)];
      }
      ++scan;
      if (n % 5000 == 4999) {
        ++scan;  // a lost scan
      }
      if (n == 12345) {
        processor->reset();
        processor->process_volts(scan++, t, std::span<const double>(volts.data(), 5));  // wrong channel count
      }
    }
    seen = guard.count();
  }
  EXPECT_EQ(seen, 0);
  for (std::size_t s = 0; s < statuses.size(); ++s) {  // every classification path ran
    EXPECT_GT(statuses[s], 0) << to_string(static_cast<SpotStatus>(s));
  }
}

}  // namespace
}  // namespace cellguard::sensing
