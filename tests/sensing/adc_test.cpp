#include "drivers/sensing/adc.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace cellguard::sensing {
namespace {

TEST(SensingAdc, MapsCodesLinearlyOverTheRange) {
  const AdcRange range;  // 0..5 V, 12 bit
  EXPECT_DOUBLE_EQ(counts_to_volts(0, range), 0.0);
  EXPECT_DOUBLE_EQ(counts_to_volts(4095, range), 5.0);
  EXPECT_NEAR(counts_to_volts(2048, range), 2.50061, 1e-5);
  EXPECT_NEAR(volts_per_count(range), 1.221e-3, 1e-6);
}

TEST(SensingAdc, HonoursOtherRanges) {
  const AdcRange bipolar{-10.0, 10.0, 4095};
  EXPECT_DOUBLE_EQ(counts_to_volts(0, bipolar), -10.0);
  EXPECT_DOUBLE_EQ(counts_to_volts(4095, bipolar), 10.0);
}

TEST(SensingAdc, CodeAboveMaxdataIsNaN) {
  EXPECT_TRUE(std::isnan(counts_to_volts(4096, AdcRange{})));
  EXPECT_FALSE(std::isnan(counts_to_volts(4095, AdcRange{})));
}

TEST(SensingAdc, QuantisationErrorIsAtMostHalfAStep) {
  const AdcRange range;
  for (double v = 0.2; v < 3.0; v += 0.0137) {
    const auto code = static_cast<std::uint16_t>(std::lround(v / 5.0 * 4095.0));
    EXPECT_LE(std::abs(counts_to_volts(code, range) - v), 0.5 * volts_per_count(range) + 1e-12) << v;
  }
}

}  // namespace
}  // namespace cellguard::sensing
