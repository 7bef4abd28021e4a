#pragma once

#include <array>

namespace cellguard::control {

// Fixed N-point Gauss-Legendre rule on [-1, 1]; nodes and weights are computed once (Newton on P_N) at first
// use.
template <int N>
struct GaussLegendreRule {
  static constexpr int kNodes = N;
  std::array<double, N> node{};
  std::array<double, N> weight{};
};

template <int N>
const GaussLegendreRule<N>& gauss_legendre_rule();

extern template const GaussLegendreRule<8>& gauss_legendre_rule<8>();

}  // namespace cellguard::control
