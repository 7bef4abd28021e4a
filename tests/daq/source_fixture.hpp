#pragma once
// A ComediScanSource wired to a FakeComedi and a FakeClock, with the real cell's defaults.

#include <memory>

#include "drivers/daq/comedi_scan_source.hpp"
#include "fake_clock.hpp"
#include "fake_comedi.hpp"

namespace cellguard::daq::test {

inline constexpr std::int64_t kPeriod = 4'000'000;
inline constexpr std::int64_t kT0 = 1'000'000'000;  // the fake clock's time at start()

struct SourceFixture {
  explicit SourceFixture(DaqConfig config = {}) : clock(kT0) {
    auto owned = std::make_unique<FakeComedi>(&clock);
    fake = owned.get();
    source = std::make_unique<ComediScanSource>(std::move(config), std::move(owned), clock);
  }

  FakeClock clock;
  FakeComedi* fake = nullptr;  // owned by source
  std::unique_ptr<ComediScanSource> source;
};

}  // namespace cellguard::daq::test
