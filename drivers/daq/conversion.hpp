#pragma once
// Code-to-volts conversion with comedilib's polynomial (comedi_polynomial_t), evaluated here with the same
// formula as comedi_to_physical so that the per-sample path needs no library call and is testable.

#include <array>
#include <cstdint>
#include <limits>

namespace cellguard::daq {

struct ConversionPolynomial {
  // volts = sum over i <= order of coefficients[i] * (code - expansion_origin)^i
  std::array<double, 4> coefficients{};
  double expansion_origin = 0.0;
  unsigned order = 0;
};

constexpr double to_physical(std::uint32_t code, const ConversionPolynomial& p) noexcept {
  if (p.order >= p.coefficients.size()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const double x = static_cast<double>(code) - p.expansion_origin;
  double value = 0.0;
  double term = 1.0;
  for (unsigned i = 0; i <= p.order; ++i) {
    value += p.coefficients[i] * term;
    term *= x;
  }
  return value;
}

// The uncalibrated linear map of a range, the same as comedi_to_phys (without its NaN at 0 and maxdata: the
// sensing layer classifies the range ends as open wire and saturation itself).
constexpr ConversionPolynomial linear_polynomial(double min_v, double max_v, std::uint32_t maxdata) noexcept {
  ConversionPolynomial p;
  p.order = 1;
  p.coefficients[0] = min_v;
  p.coefficients[1] = maxdata == 0 ? 0.0 : (max_v - min_v) / static_cast<double>(maxdata);
  return p;
}

}  // namespace cellguard::daq
