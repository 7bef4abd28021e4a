#include "control/gauss_legendre.hpp"

#include <cmath>
#include <numbers>

namespace cellguard::control {
namespace {

GaussLegendreRule make_rule() {
  GaussLegendreRule rule;
  constexpr int n = GaussLegendreRule::kNodes;
  for (int i = 0; i < n; ++i) {
    // Chebyshev-like initial guess, then Newton on the Legendre polynomial P_n.
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double derivative = 0.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p0 = 1.0;
      double p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      derivative = n * (x * p1 - p0) / (x * x - 1.0);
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

const GaussLegendreRule& gauss_legendre_rule() {
  static const GaussLegendreRule rule = make_rule();
  return rule;
}

}  // namespace cellguard::control
