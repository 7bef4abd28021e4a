#include "control/gauss_legendre.hpp"

#include <cmath>
#include <numbers>

namespace cellguard::control {
namespace {

template <int N>
GaussLegendreRule<N> make_rule() {
  GaussLegendreRule<N> rule;
  for (int i = 0; i < N; ++i) {
    // Chebyshev-like initial guess, then Newton on the Legendre polynomial P_N.
    double x = std::cos(std::numbers::pi * (i + 0.75) / (N + 0.5));
    double derivative = 0.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p0 = 1.0;
      double p1 = x;
      for (int k = 2; k <= N; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      derivative = N * (x * p1 - p0) / (x * x - 1.0);
      const double step = p1 / derivative;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    rule.node[i] = x;
    rule.weight[i] = 2.0 / ((1.0 - x * x) * derivative * derivative);
  }
  return rule;
}

}  // namespace

template <int N>
const GaussLegendreRule<N>& gauss_legendre_rule() {
  static const GaussLegendreRule<N> rule = make_rule<N>();
  return rule;
}

template const GaussLegendreRule<8>& gauss_legendre_rule<8>();

}  // namespace cellguard::control
