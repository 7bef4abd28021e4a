#include "drivers/simcell/random.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace cellguard::simcell {
namespace {

TEST(SplitMix64, MatchesTheReferenceSequence) {
  // First outputs of the reference implementation (splitmix64.c) for seed 0.
  SplitMix64 rng(0);
  EXPECT_EQ(rng.next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(rng.next(), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(rng.next(), 0x06C45D188009454Full);
}

TEST(SplitMix64, UniformAndNormalHaveTheRightMoments) {
  SplitMix64 rng(42);
  constexpr int kN = 200000;
  double sum_u = 0.0;
  double sum_n = 0.0;
  double sum_n2 = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum_u += u;
    const double n = rng.normal();
    sum_n += n;
    sum_n2 += n * n;
  }
  EXPECT_NEAR(sum_u / kN, 0.5, 0.005);
  EXPECT_NEAR(sum_n / kN, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum_n2 / kN), 1.0, 0.01);
}

TEST(SplitMix64, DerivedStreamsDiffer) {
  EXPECT_NE(derive_seed(1, 0), derive_seed(1, 1));
  EXPECT_NE(derive_seed(1, 0), derive_seed(2, 0));
  EXPECT_EQ(derive_seed(7, 3), derive_seed(7, 3));
}

}  // namespace
}  // namespace cellguard::simcell
