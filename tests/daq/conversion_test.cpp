#include "drivers/daq/conversion.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace cellguard::daq::test {
namespace {

TEST(DaqConversion, LinearPolynomialIsComediToPhys) {
  const ConversionPolynomial p = linear_polynomial(0.0, 5.0, 4095);
  EXPECT_DOUBLE_EQ(to_physical(0, p), 0.0);
  EXPECT_DOUBLE_EQ(to_physical(4095, p), 5.0);
  EXPECT_DOUBLE_EQ(to_physical(2048, p), 2048.0 * 5.0 / 4095.0);
  const ConversionPolynomial bipolar = linear_polynomial(-10.0, 10.0, 4095);
  EXPECT_DOUBLE_EQ(to_physical(0, bipolar), -10.0);
  EXPECT_DOUBLE_EQ(to_physical(4095, bipolar), 10.0);
}

TEST(DaqConversion, PolynomialAroundItsExpansionOrigin) {
  ConversionPolynomial p;
  p.order = 2;
  p.coefficients = {1.0, 0.5, 0.25, 99.0};  // the coefficient above the order is ignored
  p.expansion_origin = 2.0;
  // 1 + 0.5 * (6 - 2) + 0.25 * (6 - 2)^2
  EXPECT_DOUBLE_EQ(to_physical(6, p), 7.0);
  EXPECT_DOUBLE_EQ(to_physical(2, p), 1.0);
}

TEST(DaqConversion, OrderBeyondTheCoefficientsIsNaN) {
  ConversionPolynomial p;
  p.order = 4;
  EXPECT_TRUE(std::isnan(to_physical(10, p)));
}

}  // namespace
}  // namespace cellguard::daq::test
