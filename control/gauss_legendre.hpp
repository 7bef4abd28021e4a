#pragma once

#include <array>

namespace cellguard::control {

// Fixed Gauss-Legendre rule on [-1, 1]; nodes and weights are computed once (Newton on P_n) at first use.
struct GaussLegendreRule {
  static constexpr int kNodes = 8;
  std::array<double, kNodes> node{};
  std::array<double, kNodes> weight{};
};

const GaussLegendreRule& gauss_legendre_rule();

}  // namespace cellguard::control
