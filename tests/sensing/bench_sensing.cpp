// Per-scan cost of the Sharp conversion: counts -> volts -> median -> freshness -> metres -> classification
// for a 20-spot scan (target: well under 10 us).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "drivers/sensing/nominal_curve.hpp"
#include "drivers/sensing/spot_processor.hpp"
#include "tests/sensing/sharp_signal.hpp"

namespace {

using namespace cellguard::sensing;

constexpr std::size_t kSpots = 20;
constexpr std::size_t kRecordedScans = 4096;

// Scans of a moving scene: each spot's target sweeps 0.2-1.5 m, with sensor hold, noise and LED spikes.
std::vector<std::array<std::uint16_t, kSpots>> record_scans() {
  std::vector<testing::SharpSignal> signals;
  for (std::size_t i = 0; i < kSpots; ++i) {
    signals.emplace_back(0.0383 + 0.0005 * static_cast<double>(i), 0.002, static_cast<std::uint32_t>(i + 11),
                         0.0017 * static_cast<double>(i));
  }
  testing::Lcg spikes(99);
  std::vector<std::array<std::uint16_t, kSpots>> scans(kRecordedScans);
  for (std::size_t n = 0; n < kRecordedScans; ++n) {
    const double t = 0.004 * static_cast<double>(n);
    for (std::size_t i = 0; i < kSpots; ++i) {
      const double phase = static_cast<double>((n + 97 * i) % 1000) / 1000.0;
      signals[i].set_target(nominal_table().volts_at(0.2 + 1.3 * phase));
      double v = signals[i].sample(t);
      if (spikes.next() > 0.98) {
        v = 2.9;
      }
      scans[n][i] = static_cast<std::uint16_t>(std::clamp(v / 5.0 * 4095.0, 0.0, 4095.0));
    }
  }
  return scans;
}

void BM_ProcessScan20Spots(benchmark::State& state) {
  const auto scans = record_scans();
  SensingConfig config;
  config.spot_count = kSpots;
  const std::vector<CalibrationTable> tables(kSpots, nominal_table());
  auto processor = std::make_unique<SpotProcessor>(config, tables);
  std::uint64_t scan = 0;
  for (auto _ : state) {
    const auto& counts = scans[scan % kRecordedScans];
    const SensingFrame& frame = processor->process_counts(scan, 0.004 * static_cast<double>(scan), counts);
    benchmark::DoNotOptimize(frame.spots[scan % kSpots].distance_m);
    ++scan;
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kSpots));
}
BENCHMARK(BM_ProcessScan20Spots);

void BM_ConvertOnly20Spots(benchmark::State& state) {
  const auto scans = record_scans();
  const CalibrationTable& table = nominal_table();
  const AdcRange range;
  std::size_t n = 0;
  for (auto _ : state) {
    const auto& counts = scans[n++ % kRecordedScans];
    double sum = 0.0;
    for (const std::uint16_t c : counts) {
      sum += table.distance_at(counts_to_volts(std::max<std::uint16_t>(c, 1), range));
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kSpots));
}
BENCHMARK(BM_ConvertOnly20Spots);

}  // namespace
