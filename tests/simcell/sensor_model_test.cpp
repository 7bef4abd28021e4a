#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "drivers/simcell/ray_cast.hpp"
#include "drivers/simcell/sharp_curve.hpp"
#include "drivers/simcell/spot_sensor.hpp"

namespace cellguard::simcell {
namespace {

constexpr double kDaqPeriod = 0.004;  // 250 Hz

SensorParams quiet() {
  SensorParams p;
  p.noise_v = 0.0;
  p.daq_noise_v = 0.0;
  p.spike_probability = 0.0;
  return p;
}

TEST(SharpCurve, FollowsTheDatasheetPoints) {
  EXPECT_DOUBLE_EQ(sharp_volts(0.20), 2.50);
  EXPECT_DOUBLE_EQ(sharp_volts(0.50), 1.24);
  EXPECT_DOUBLE_EQ(sharp_volts(0.80), 0.82);
  EXPECT_DOUBLE_EQ(sharp_volts(1.50), 0.435);
  EXPECT_NEAR(sharp_volts(0.25), 2.25, 1e-12);  // linear between points
}

TEST(SharpCurve, FallsWithDistanceBeyondThePeak) {
  for (double d = kSharpPeakDistance; d < kSharpMaxRange; d += 0.005) {
    EXPECT_LT(sharp_volts(d + 0.005), sharp_volts(d)) << d;
  }
  // Output change 150 cm -> 20 cm within the datasheet's 1.8-2.3 V.
  const double swing = sharp_volts(0.20) - sharp_volts(1.50);
  EXPECT_GT(swing, 1.8);
  EXPECT_LT(swing, 2.3);
}

TEST(SharpCurve, FoldsBackBelowThePeak) {
  for (double d = 0.0; d < kSharpPeakDistance - 1e-9; d += 0.005) {
    EXPECT_LT(sharp_volts(d), sharp_volts(d + 0.005)) << d;
  }
  // Close surfaces read like far ones: 6 cm gives the voltage of 30-40 cm, 3 cm that of 50-70 cm.
  EXPECT_LT(sharp_volts(0.06), sharp_volts(0.30));
  EXPECT_GT(sharp_volts(0.06), sharp_volts(0.40));
  EXPECT_LT(sharp_volts(0.03), sharp_volts(0.50));
  EXPECT_GT(sharp_volts(0.03), sharp_volts(0.70));
  EXPECT_GT(sharp_volts(kSharpPeakDistance), sharp_volts(0.15));
}

TEST(SharpCurve, NoReturnBeyondTheRange) {
  EXPECT_DOUBLE_EQ(sharp_volts(kNoHit), kNoReturnVolts);
  EXPECT_DOUBLE_EQ(sharp_volts(5.0), kNoReturnVolts);
  EXPECT_DOUBLE_EQ(sharp_volts(std::nan("")), kNoReturnVolts);
  EXPECT_GT(kNoReturnVolts, 0.25);  // never mistaken for an open wire
}

TEST(DaqQuantisation, TwelveBitsOnZeroToFiveVolts) {
  const DaqRange range;
  EXPECT_EQ(volts_to_counts(0.0, range), 0);
  EXPECT_EQ(volts_to_counts(5.0, range), 4095);
  EXPECT_EQ(volts_to_counts(7.0, range), 4095);
  EXPECT_EQ(volts_to_counts(-1.0, range), 0);
  EXPECT_EQ(volts_to_counts(std::nan(""), range), 0);
  const double lsb = 5.0 / 4095.0;
  EXPECT_EQ(volts_to_counts(1000 * lsb, range), 1000);
  EXPECT_EQ(volts_to_counts(1000.49 * lsb, range), 1000);
  EXPECT_EQ(volts_to_counts(1000.51 * lsb, range), 1001);
}

TEST(SpotSensor, NoiselessOutputIsTheQuantisedCurve) {
  SpotSensor sensor(quiet(), 1);
  double t = 0.0;
  for (const double d : {0.05, 0.2, 0.45, 0.8, 1.2, kNoHit}) {
    std::uint16_t counts = 0;
    for (int k = 0; k < 20; ++k) {  // longer than one update period
      counts = sensor.sample(t, d);
      t += kDaqPeriod;
    }
    EXPECT_EQ(counts, volts_to_counts(sharp_volts(d), DaqRange{})) << d;
  }
}

TEST(SpotSensor, HoldsEachMeasurementForAbout38ms) {
  SensorParams params = quiet();
  SpotSensor sensor(params, 2);
  EXPECT_NEAR(sensor.update_period_s(), 0.0383, 0.0020 + 1e-12);
  // The target moves every DAQ sample, so the output changes exactly at the sensor's updates.
  std::vector<int> runs;
  std::uint16_t previous = 0;
  int run = 0;
  for (int k = 0; k < 2500; ++k) {
    const double d = 0.3 + 0.4 * (k % 100) / 100.0;
    const std::uint16_t counts = sensor.sample(k * kDaqPeriod, d);
    if (k > 0 && counts != previous) {
      runs.push_back(run);
      run = 0;
    }
    ++run;
    previous = counts;
  }
  ASSERT_GT(runs.size(), 200u);
  for (std::size_t i = 1; i < runs.size(); ++i) {  // the first run starts at an arbitrary phase
    EXPECT_GE(runs[i], 7) << i;                    // datasheet: each value repeats 7 to 12 times at 250 Hz
    EXPECT_LE(runs[i], 12) << i;
  }
  const double seconds = 2500 * kDaqPeriod;
  EXPECT_NEAR(seconds / static_cast<double>(sensor.updates()), sensor.update_period_s(), 0.0005);
}

TEST(SpotSensor, SpotsAreNotSynchronised) {
  int distinct_phases = 0;
  int distinct_periods = 0;
  const SpotSensor first(SensorParams{}, derive_seed(9, 0));
  for (std::uint64_t i = 1; i < 20; ++i) {
    const SpotSensor other(SensorParams{}, derive_seed(9, i));
    distinct_phases += std::abs(other.first_update_s() - first.first_update_s()) > 1e-4;
    distinct_periods += std::abs(other.update_period_s() - first.update_period_s()) > 1e-6;
    EXPECT_GE(other.first_update_s(), 0.0);
    EXPECT_LT(other.first_update_s(), other.update_period_s());
  }
  EXPECT_GE(distinct_phases, 17);
  EXPECT_EQ(distinct_periods, 19);
}

TEST(SpotSensor, NoiseHasTheConfiguredSpread) {
  SensorParams params = quiet();
  params.daq_noise_v = 0.01;  // 8 LSB: quantisation adds little
  SpotSensor sensor(params, 3);
  const double mean_counts = sharp_volts(0.5) / 5.0 * 4095.0;
  double sum2 = 0.0;
  constexpr int kN = 20000;
  for (int k = 0; k < kN; ++k) {
    const double e = sensor.sample(k * kDaqPeriod, 0.5) - mean_counts;
    sum2 += e * e;
  }
  EXPECT_NEAR(std::sqrt(sum2 / kN) * 5.0 / 4095.0, 0.01, 0.0005);
}

TEST(SpotSensor, SpikesReadNearerForOneSample) {
  SensorParams params = quiet();
  params.spike_probability = 0.02;
  SpotSensor sensor(params, 4);
  const std::uint16_t level = volts_to_counts(sharp_volts(0.6), params.daq);
  int spikes = 0;
  constexpr int kN = 50000;
  for (int k = 0; k < kN; ++k) {
    const std::uint16_t counts = sensor.sample(k * kDaqPeriod, 0.6);
    if (counts != level) {
      ++spikes;
      EXPECT_GE(counts, volts_to_counts(sharp_volts(0.6) + params.spike_min_v, params.daq) - 1);
      EXPECT_LE(counts, volts_to_counts(sharp_volts(0.6) + params.spike_max_v, params.daq) + 1);
    }
  }
  EXPECT_NEAR(spikes / static_cast<double>(kN), 0.02, 0.003);
}

TEST(SpotSensor, GainSpreadScalesEachSpot) {
  SensorParams params = quiet();
  params.gain_spread = 0.12;
  double lo = 2.0;
  double hi = 0.0;
  for (std::uint64_t i = 0; i < 40; ++i) {
    const SpotSensor sensor(params, derive_seed(1, i));
    lo = std::min(lo, sensor.gain());
    hi = std::max(hi, sensor.gain());
  }
  EXPECT_GE(lo, 0.88);
  EXPECT_LE(hi, 1.12);
  EXPECT_GT(hi - lo, 0.1);
}

// Counts of a sensor watching a surface at 0.5 m from t = 0 to 3 s with one fault in [1, 2).
std::vector<std::uint16_t> run_with(const FaultWindow& fault) {
  SensorParams params;  // default noise, no spikes so that the checks are exact
  params.spike_probability = 0.0;
  SpotSensor sensor(params, 5);
  sensor.add_fault(fault);
  std::vector<std::uint16_t> out;
  for (int k = 0; k < 750; ++k) {
    out.push_back(sensor.sample(k * kDaqPeriod, 0.5));
  }
  return out;
}

constexpr int kFaultBegin = 250;  // sample index of t = 1 s
constexpr int kFaultEnd = 500;

TEST(SpotFaults, OpenWireReadsNearZero) {
  FaultWindow fault;
  fault.kind = FaultKind::kOpenWire;
  fault.start_s = 1.0;
  fault.end_s = 2.0;
  const auto counts = run_with(fault);
  const std::uint16_t healthy = volts_to_counts(sharp_volts(0.5), DaqRange{});
  for (int k = 0; k < 750; ++k) {
    if (k >= kFaultBegin && k < kFaultEnd) {
      EXPECT_LE(counts[k], 8) << k;  // 0 V plus board noise
    } else {
      EXPECT_NEAR(counts[k], healthy, 12) << k;
    }
  }
}

TEST(SpotFaults, StuckFreezesTheLastCode) {
  FaultWindow fault;
  fault.kind = FaultKind::kStuck;
  fault.start_s = 1.0;
  fault.end_s = 2.0;
  const auto counts = run_with(fault);
  for (int k = kFaultBegin; k < kFaultEnd; ++k) {
    EXPECT_EQ(counts[k], counts[kFaultBegin - 1]) << k;
  }
  // Outside the window the board noise moves the code.
  int changes = 0;
  for (int k = kFaultEnd + 1; k < 750; ++k) {
    changes += counts[k] != counts[k - 1];
  }
  EXPECT_GT(changes, 20);

  fault.stuck_v = 3.3;
  const auto at_value = run_with(fault);
  for (int k = kFaultBegin; k < kFaultEnd; ++k) {
    EXPECT_EQ(at_value[k], volts_to_counts(3.3, DaqRange{})) << k;
  }
}

TEST(SpotFaults, NoiseBurstWidensTheSpread) {
  FaultWindow fault;
  fault.kind = FaultKind::kNoiseBurst;
  fault.start_s = 1.0;
  fault.end_s = 2.0;
  fault.sigma_v = 0.3;
  const auto counts = run_with(fault);
  const double level = sharp_volts(0.5) / 5.0 * 4095.0;
  const auto rms_volts = [&](int from, int to) {
    double sum2 = 0.0;
    for (int k = from; k < to; ++k) {
      sum2 += (counts[k] - level) * (counts[k] - level);
    }
    return std::sqrt(sum2 / (to - from)) * 5.0 / 4095.0;
  };
  EXPECT_NEAR(rms_volts(kFaultBegin, kFaultEnd), 0.3, 0.05);
  EXPECT_LT(rms_volts(0, kFaultBegin), 0.02);
  EXPECT_LT(rms_volts(kFaultEnd, 750), 0.02);
}

TEST(SpotFaults, RefusesEmptyWindowsAndTooMany) {
  SpotSensor sensor(SensorParams{}, 1);
  FaultWindow empty;
  empty.start_s = 2.0;
  empty.end_s = 2.0;
  EXPECT_THROW(sensor.add_fault(empty), std::invalid_argument);
  FaultWindow ok;
  ok.end_s = 1.0;
  for (std::size_t i = 0; i < kMaxFaultsPerSpot; ++i) {
    sensor.add_fault(ok);
  }
  EXPECT_THROW(sensor.add_fault(ok), std::invalid_argument);
}

}  // namespace
}  // namespace cellguard::simcell
