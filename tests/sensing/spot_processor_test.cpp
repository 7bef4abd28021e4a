#include "drivers/sensing/spot_processor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "drivers/sensing/nominal_curve.hpp"
#include "tests/sensing/sharp_signal.hpp"

namespace cellguard::sensing {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kScan = 0.004;

// Nominal curve: V(0.20 m) = 2.50 V (fold-back threshold), V(0.80 m) = 0.82 V, table ends at 1.50 m / 0.435
// V.
double volts_at(double distance_m) { return nominal_table().volts_at(distance_m); }

SensingConfig one_spot() {
  SensingConfig config;
  config.spot_count = 1;
  return config;
}

// Feeds one spot scan by scan at 250 Hz.
class OneSpot {
 public:
  explicit OneSpot(const SensingConfig& config = one_spot()) : processor_(config, tables(config)) {}

  SpotReading feed(double volts) {
    const double v[1] = {volts};
    const SpotReading r = processor_.process_volts(scan_, time(), v).spots[0];
    ++scan_;
    return r;
  }
  SpotReading feed_counts(std::uint16_t code) {
    const std::uint16_t c[1] = {code};
    const SpotReading r = processor_.process_counts(scan_, time(), c).spots[0];
    ++scan_;
    return r;
  }
  // Feeds n equal samples and returns the last reading.
  SpotReading hold(double volts, int n) {
    SpotReading r;
    for (int i = 0; i < n; ++i) {
      r = feed(volts);
    }
    return r;
  }
  double time() const { return 1.0 + kScan * static_cast<double>(scan_); }
  std::uint64_t scan() const { return scan_; }
  void skip_scan() { ++scan_; }
  SpotProcessor& processor() { return processor_; }

 private:
  static std::vector<CalibrationTable> tables(const SensingConfig& config) {
    return std::vector<CalibrationTable>(config.spot_count, nominal_table());
  }
  SpotProcessor processor_;
  std::uint64_t scan_ = 100;
};

void expect_status(const SpotReading& r, SpotStatus status, SpotReason reason) {
  EXPECT_EQ(r.status, status) << to_string(r.status) << " (" << to_string(r.reason) << ")";
  EXPECT_EQ(r.reason, reason) << to_string(r.reason);
}

TEST(SensingSpotProcessor, ValidDistance) {
  OneSpot spot;
  const SpotReading r = spot.hold(1.24, 5);
  expect_status(r, SpotStatus::kValid, SpotReason::kNone);
  EXPECT_NEAR(r.distance_m, 0.50, 1e-9);
  EXPECT_DOUBLE_EQ(r.volts, 1.24);
}

TEST(SensingSpotProcessor, NotReadyUntilThreeSamples) {
  OneSpot spot;
  expect_status(spot.feed(1.24), SpotStatus::kFault, SpotReason::kNotReady);
  expect_status(spot.feed(1.24), SpotStatus::kFault, SpotReason::kNotReady);
  expect_status(spot.feed(1.24), SpotStatus::kValid, SpotReason::kNone);
}

TEST(SensingSpotProcessor, NothingInRangeBeyondMaxRange) {
  OneSpot spot;
  const SpotReading far = spot.hold(0.60, 5);  // 1.10 m
  expect_status(far, SpotStatus::kNothingInRange, SpotReason::kBeyondMaxRange);
  EXPECT_NEAR(far.distance_m, 1.10, 1e-9);
  OneSpot beyond_table;
  expect_status(beyond_table.hold(0.30, 5), SpotStatus::kNothingInRange, SpotReason::kBeyondMaxRange);
  OneSpot edge;  // at max range exactly: still a detection
  expect_status(edge.hold(volts_at(0.80), 5), SpotStatus::kValid, SpotReason::kNone);
}

TEST(SensingSpotProcessor, MaxRangeIsConfigurable) {
  SensingConfig config = one_spot();
  config.max_range_m = 1.2;
  OneSpot spot(config);
  const SpotReading r = spot.hold(0.60, 5);
  expect_status(r, SpotStatus::kValid, SpotReason::kNone);
  EXPECT_NEAR(r.distance_m, 1.10, 1e-9);
}

TEST(SensingSpotProcessor, OpenWireIsAFaultNeverNothingInRange) {
  OneSpot spot;
  const SpotReading r = spot.hold(0.05, 5);
  expect_status(r, SpotStatus::kFault, SpotReason::kOpenWire);
  EXPECT_TRUE(std::isnan(r.distance_m));
  EXPECT_TRUE(std::isinf(r.age_s));
  OneSpot counts;
  for (int i = 0; i < 4; ++i) {
    counts.feed_counts(0);
  }
  expect_status(counts.feed_counts(0), SpotStatus::kFault, SpotReason::kOpenWire);
  OneSpot just_above;  // 0.16 V is below the table's far end: nothing in range, not a fault
  expect_status(just_above.hold(0.16, 5), SpotStatus::kNothingInRange, SpotReason::kBeyondMaxRange);
}

TEST(SensingSpotProcessor, NaNIsAFaultWhileInTheWindow) {
  OneSpot spot;
  spot.hold(1.24, 5);
  expect_status(spot.feed(kNaN), SpotStatus::kFault, SpotReason::kNotANumber);
  expect_status(spot.feed(1.24), SpotStatus::kFault, SpotReason::kNotANumber);
  expect_status(spot.feed(1.24), SpotStatus::kFault, SpotReason::kNotANumber);
  expect_status(spot.feed(1.24), SpotStatus::kValid, SpotReason::kNone);
  OneSpot impossible_code;
  for (int i = 0; i < 3; ++i) {
    impossible_code.feed_counts(1000);
  }
  expect_status(impossible_code.feed_counts(5000), SpotStatus::kFault, SpotReason::kNotANumber);
}

TEST(SensingSpotProcessor, SaturationIsAFault) {
  OneSpot counts;
  for (int i = 0; i < 4; ++i) {
    counts.feed_counts(4095);
  }
  expect_status(counts.feed_counts(4095), SpotStatus::kFault, SpotReason::kSaturated);
  OneSpot volts;
  expect_status(volts.hold(3.7, 5), SpotStatus::kFault, SpotReason::kSaturated);
  OneSpot peak;  // the sensor's own peak (2.8 V at 15 cm) is fold-back, not saturation
  expect_status(peak.hold(2.8, 5), SpotStatus::kMinRange, SpotReason::kFoldBack);
}

TEST(SensingSpotProcessor, FoldBackZoneCountsAsDetectionAtMinRange) {
  OneSpot spot;
  const SpotReading r = spot.hold(2.6, 5);
  expect_status(r, SpotStatus::kMinRange, SpotReason::kFoldBack);
  EXPECT_DOUBLE_EQ(r.distance_m, 0.20);
  OneSpot at_threshold;  // at V(20 cm) exactly
  expect_status(at_threshold.hold(2.50, 5), SpotStatus::kMinRange, SpotReason::kFoldBack);
  OneSpot below;
  const SpotReading just_out = below.hold(2.49, 5);
  expect_status(just_out, SpotStatus::kValid, SpotReason::kNone);
  EXPECT_GT(just_out.distance_m, 0.20);
}

TEST(SensingSpotProcessor, MedianRemovesASingleSampleSpike) {
  OneSpot spot;
  testing::SharpSignal signal(0.0383, 0.001, 1, spot.time());
  signal.set_target(1.24);
  int checked = 0;
  for (int i = 0; i < 500; ++i) {
    double v = signal.sample(spot.time());
    if (i % 17 == 5) {
      v = 2.9;  // an LED burst: reads as very near
    }
    const SpotReading r = spot.feed(v);
    if (i >= 2) {
      expect_status(r, SpotStatus::kValid, SpotReason::kNone);
      EXPECT_NEAR(r.distance_m, 0.50, 0.005);
      EXPECT_EQ(r.fresh, i == 2);  // the spike is not a new value
      ++checked;
    }
  }
  EXPECT_EQ(checked, 498);
}

TEST(SensingSpotProcessor, TwoSampleSpikeIsNotRemoved) {
  // The median of 3 removes one-sample spikes only: two in a row pass (and read as fold-back).
  OneSpot spot;
  spot.hold(1.24, 5);
  spot.feed(2.9);
  expect_status(spot.feed(2.9), SpotStatus::kMinRange, SpotReason::kFoldBack);
}

TEST(SensingSpotProcessor, StuckChannelAfterTheConfiguredTime) {
  OneSpot spot;                     // stuck_time_s = 0.5: the first sample at t0, stuck once t - t0 > 0.5 s
  for (int i = 0; i <= 124; ++i) {  // up to 0.496 s unchanged
    const SpotReading r = spot.feed(1.24);
    if (i >= 2) {
      ASSERT_EQ(r.status, SpotStatus::kValid) << i;
    }
  }
  spot.feed(1.24);  // 0.500 s: the boundary itself is left to rounding
  expect_status(spot.feed(1.24), SpotStatus::kFault, SpotReason::kStuck);
  // Any change of the raw value shows a live channel.
  expect_status(spot.feed(1.2412), SpotStatus::kValid, SpotReason::kNone);
}

TEST(SensingSpotProcessor, StuckTimeIsConfigurable) {
  SensingConfig config = one_spot();
  config.stuck_time_s = 0.1;
  OneSpot spot(config);
  expect_status(spot.hold(1.24, 30), SpotStatus::kFault, SpotReason::kStuck);
}

TEST(SensingSpotProcessor, NoisyChannelIsNeverStuck) {
  OneSpot spot;
  testing::Lcg noise(3);
  const std::uint16_t held = 1016;  // about 1.24 V
  for (int i = 0; i < 2500; ++i) {  // 10 s of a static scene with one-code noise
    const auto code = static_cast<std::uint16_t>(held + (noise.next() > 0.6 ? 1 : 0));
    const SpotReading r = spot.feed_counts(code);
    if (i >= 2) {
      ASSERT_EQ(r.status, SpotStatus::kValid) << i << " " << to_string(r.reason);
    }
  }
}

TEST(SensingSpotProcessor, ImplausibleNearToFarJumpLatchesMinRange) {
  OneSpot spot;
  spot.hold(volts_at(0.28), 10);
  SpotReading r = spot.feed(volts_at(0.60));  // one sensor update later: 0.32 m farther
  r = spot.feed(volts_at(0.60));              // the median now shows it
  expect_status(r, SpotStatus::kMinRange, SpotReason::kImplausibleJump);
  EXPECT_DOUBLE_EQ(r.distance_m, 0.20);
  EXPECT_TRUE(r.fresh);
  const double jump_time = spot.time() - kScan;
  while (spot.time() < jump_time + 0.25 - 1e-9) {
    expect_status(spot.feed(volts_at(0.60)), SpotStatus::kMinRange, SpotReason::kImplausibleJump);
  }
  r = spot.feed(volts_at(0.60));
  expect_status(r, SpotStatus::kValid, SpotReason::kNone);
  EXPECT_NEAR(r.distance_m, 0.60, 1e-9);
}

TEST(SensingSpotProcessor, LeavingTheFoldBackZoneFarIsAJump) {
  OneSpot spot;
  spot.hold(2.7, 10);  // very near
  expect_status(spot.hold(volts_at(0.40), 2), SpotStatus::kMinRange, SpotReason::kImplausibleJump);
}

TEST(SensingSpotProcessor, PlausibleRecessionStaysValid) {
  OneSpot spot;  // 6 cm per 40 ms = 1.5 m/s away from the sensor
  for (double d = 0.30; d <= 0.78; d += 0.06) {
    const SpotReading r = spot.hold(volts_at(d), 10);
    expect_status(r, SpotStatus::kValid, SpotReason::kNone);
    EXPECT_NEAR(r.distance_m, d, 1e-9);
  }
}

TEST(SensingSpotProcessor, FarToNearIsNotAJump) {
  OneSpot spot;
  spot.hold(0.60, 10);
  const SpotReading r = spot.hold(volts_at(0.40), 2);
  expect_status(r, SpotStatus::kValid, SpotReason::kNone);
}

TEST(SensingSpotProcessor, JumpFromANearDetectionToNothingIsAJump) {
  OneSpot spot;
  spot.hold(volts_at(0.28), 10);
  expect_status(spot.hold(0.30, 2), SpotStatus::kMinRange, SpotReason::kImplausibleJump);
}

TEST(SensingSpotProcessor, FarDetectionThatDisappearsIsNotAJump) {
  // From 0.50 m nothing gets nearer than the curve's peak (0.15 m, where readings start to fold back)
  // within one sensor update at 2 m/s.
  OneSpot spot;
  spot.hold(volts_at(0.50), 10);
  expect_status(spot.hold(0.30, 2), SpotStatus::kNothingInRange, SpotReason::kBeyondMaxRange);
  OneSpot near_bound;  // just within reach: 0.15 + 0.146 m
  near_bound.hold(volts_at(0.29), 10);
  expect_status(near_bound.hold(0.30, 2), SpotStatus::kMinRange, SpotReason::kImplausibleJump);
  // Just out of reach: a body at 0.31 m is still beyond the peak one update later, so it would read
  // "minimum range" itself, never far.
  OneSpot out_of_reach;
  out_of_reach.hold(volts_at(0.31), 10);
  const SpotReading r = out_of_reach.hold(volts_at(0.60), 2);
  expect_status(r, SpotStatus::kValid, SpotReason::kNone);
  EXPECT_NEAR(r.distance_m, 0.60, 1e-9);
}

TEST(SensingSpotProcessor, ChangesBeyondMaxRangeAreNotJumps) {
  OneSpot spot;
  spot.hold(volts_at(0.90), 10);
  expect_status(spot.hold(volts_at(1.40), 2), SpotStatus::kNothingInRange, SpotReason::kBeyondMaxRange);
}

TEST(SensingSpotProcessor, FreshValuesAndAgeFollowTheSensorUpdates) {
  OneSpot spot;
  testing::SharpSignal signal(0.0383, 0.0005, 9, spot.time() + 0.0101);
  int fresh = 0;
  double max_age = 0.0;
  for (int i = 0; i < 500; ++i) {  // 2 s
    signal.set_target(i % 20 < 10 ? 1.20 : 1.30);
    const SpotReading r = spot.feed(signal.sample(spot.time()));
    if (i < 3) {
      continue;
    }
    ASSERT_EQ(r.status, SpotStatus::kValid);
    if (r.fresh) {
      ++fresh;
      EXPECT_NEAR(r.age_s, kScan, 1e-9);  // the median shows a new value one scan after it appeared
    }
    max_age = std::max(max_age, r.age_s);
  }
  // Target changes every 40 ms, the sensor updates every 38.3 ms: about one new value per 40 ms.
  EXPECT_GE(fresh, 45);
  EXPECT_LE(fresh, 52);
  EXPECT_LE(max_age, 0.0383 + 0.040 + kScan + 1e-9);
}

TEST(SensingSpotProcessor, HeldValueAgeGrows) {
  OneSpot spot;
  testing::SharpSignal signal(0.0383, 0.0005, 5, spot.time());
  signal.set_target(1.24);
  SpotReading r;
  for (int i = 0; i < 3; ++i) {
    r = spot.feed(signal.sample(spot.time()));
  }
  EXPECT_TRUE(r.fresh);
  const double first_age = r.age_s;
  for (int i = 0; i < 50; ++i) {
    r = spot.feed(signal.sample(spot.time()));
    EXPECT_FALSE(r.fresh);
  }
  EXPECT_NEAR(r.age_s, first_age + 50 * kScan, 1e-9);
}

TEST(SensingSpotProcessor, GapInScanNumbersRestartsTheFilters) {
  OneSpot spot;
  spot.hold(1.24, 5);
  spot.skip_scan();
  expect_status(spot.feed(1.24), SpotStatus::kFault, SpotReason::kNotReady);
  expect_status(spot.feed(1.24), SpotStatus::kFault, SpotReason::kNotReady);
  expect_status(spot.feed(1.24), SpotStatus::kValid, SpotReason::kNone);
}

TEST(SensingSpotProcessor, ResetRestartsTheFilters) {
  OneSpot spot;
  spot.hold(1.24, 5);
  spot.processor().reset();
  expect_status(spot.feed(1.24), SpotStatus::kFault, SpotReason::kNotReady);
}

TEST(SensingSpotProcessor, WrongChannelCountIsBadInput) {
  SensingConfig config;
  config.spot_count = 3;
  SpotProcessor processor(config, std::vector<CalibrationTable>(3, nominal_table()));
  const double two[2] = {1.24, 1.24};
  const SensingFrame& frame = processor.process_volts(1, 0.004, two);
  ASSERT_EQ(frame.spot_count, 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    expect_status(frame.spots[i], SpotStatus::kFault, SpotReason::kBadInput);
  }
}

TEST(SensingSpotProcessor, EachSpotUsesItsOwnTable) {
  SensingConfig config;
  config.spot_count = 2;
  std::vector<CalibrationPoint> brighter;
  for (const CalibrationPoint& p : kNominalCurve) {
    brighter.push_back({p.distance_m, 1.1 * p.volts});
  }
  const std::vector<CalibrationTable> tables{nominal_table(), CalibrationTable{brighter}};
  SpotProcessor processor(config, tables);
  const double volts[2] = {1.24 * 1.1, 1.24 * 1.1};
  const SensingFrame* frame = nullptr;
  for (std::uint64_t scan = 0; scan < 3; ++scan) {
    frame = &processor.process_volts(scan, 0.004 * static_cast<double>(scan), volts);
  }
  EXPECT_NEAR(frame->spots[1].distance_m, 0.50, 1e-9);
  EXPECT_LT(frame->spots[0].distance_m, 0.47);
}

TEST(SensingSpotProcessor, VoltageSweepNeverReportsAFaultAsNothingInRange) {
  for (double v = 0.0; v <= 5.0; v += 0.005) {
    OneSpot spot;
    const SpotReading r = spot.hold(v, 3);
    if (v < 0.15) {
      EXPECT_EQ(r.status, SpotStatus::kFault) << v;
    } else if (v < 0.82) {
      EXPECT_EQ(r.status, SpotStatus::kNothingInRange) << v;
    } else if (v < 2.50) {
      EXPECT_EQ(r.status, SpotStatus::kValid) << v;
    } else if (v < 3.6) {
      EXPECT_EQ(r.status, SpotStatus::kMinRange) << v;
    } else {
      EXPECT_EQ(r.status, SpotStatus::kFault) << v;
    }
  }
}

TEST(SensingSpotProcessor, RefusesAnInconsistentConfiguration) {
  const std::vector<CalibrationTable> one{nominal_table()};
  SensingConfig config = one_spot();
  config.spot_count = 0;
  EXPECT_THROW(SpotProcessor(config, {}), std::invalid_argument);
  config = one_spot();
  config.max_range_m = 0.1;
  EXPECT_THROW(SpotProcessor(config, one), std::invalid_argument);
  config = one_spot();
  EXPECT_THROW(SpotProcessor(config, std::vector<CalibrationTable>(2, nominal_table())),
               std::invalid_argument);
  config = one_spot();
  EXPECT_NO_THROW(SpotProcessor(config, one));
  config.fold_back_peak_m = 0.25;  // beyond min_range_m (0.20): the peak lies inside the minimum range
  EXPECT_THROW(SpotProcessor(config, one), std::invalid_argument);

  std::vector<CalibrationPoint> short_range;  // 0.30 .. 0.75 m does not cover 0.20 .. 0.80 m
  for (int i = 0; i < 10; ++i) {
    const double d = 0.30 + 0.05 * i;
    short_range.push_back({d, volts_at(d)});
  }
  const std::vector<CalibrationTable> tables{CalibrationTable{short_range}};
  try {
    SpotProcessor processor(one_spot(), tables);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tables[0]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cellguard::sensing
