// The simulated board reads the wiring it is configured with: sample to sample, a spot at a fixed distance
// moves more read single-ended against the board's ground than against AISENSE, and least differentially
// (docs/daq.md, "Noise by wiring"). The sensor's own noise and spikes are the same in every mode.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "drivers/simcell/spot_sensor.hpp"
#include "drivers/simdaq/simulated_scan_source.hpp"

namespace cellguard::simdaq {
namespace {

// Standard deviation (in codes) of the board's samples of one held sensor output at 0.5 m: the sensor
// measures once (its update period is longer than the 4 ms between the samples), so what moves is the
// board's noise.
double sample_spread_codes(daq::Aref reference) {
  simcell::SensorParams params = sensor_params(reference);
  params.spike_probability = 0.0;
  params.update_period_s = 1e6;  // one measurement, held
  params.update_period_spread_s = 0.0;
  simcell::SpotSensor sensor(params, 42);
  double sum = 0.0;
  double sum_sq = 0.0;
  constexpr int kSamples = 20000;
  for (int i = 0; i < kSamples; ++i) {
    const double code = sensor.sample(0.004 * i, 0.5);
    sum += code;
    sum_sq += code * code;
  }
  const double mean = sum / kSamples;
  return std::sqrt(sum_sq / kSamples - mean * mean);
}

TEST(WiringNoise, SingleEndedReadsNoisierThanDifferential) {
  const double rse = sample_spread_codes(daq::Aref::ground);
  const double nrse = sample_spread_codes(daq::Aref::common);
  const double diff = sample_spread_codes(daq::Aref::diff);
  EXPECT_GT(rse, nrse);
  EXPECT_GT(nrse, diff);
  EXPECT_GT(diff, 0.0);
  // RSE keeps the figure the simulator always used: 1.5 mV is 1.23 codes of 1.22 mV.
  EXPECT_NEAR(rse, 1.23, 0.15);
}

TEST(WiringNoise, OnlyTheBoardsNoiseFollowsTheWiring) {
  const simcell::SensorParams rse = sensor_params(daq::Aref::ground);
  const simcell::SensorParams diff = sensor_params(daq::Aref::diff);
  EXPECT_EQ(rse.noise_v, diff.noise_v);
  EXPECT_EQ(rse.spike_probability, diff.spike_probability);
  EXPECT_EQ(rse.daq_noise_v, simcell::SensorParams{}.daq_noise_v);  // existing logs replay unchanged
  EXPECT_LT(diff.daq_noise_v, rse.daq_noise_v);
}

}  // namespace
}  // namespace cellguard::simdaq
