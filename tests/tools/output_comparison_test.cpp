// The comparison of recorded and replayed outputs: exact is bit for bit (even -0 against +0), tolerant lets
// doubles differ within their field's tolerance but never a code or a flag.
#include "tools/replay/output_comparison.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace cellguard::replay {
namespace {

std::unique_ptr<cyclelog::CycleRecord> record() {
  auto r = std::make_unique<cyclelog::CycleRecord>();
  r->q_ref = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  r->m = 0.75;
  r->fate.resize(3);
  r->level = 2;
  return r;
}

TEST(OutputComparison, IdenticalRecordsMatchInBothModes) {
  const auto a = record();
  const auto b = record();
  EXPECT_TRUE(compare_outputs(*a, *b, Match::kExact).empty());
  EXPECT_TRUE(compare_outputs(*a, *b, Match::kTolerant).empty());
}

TEST(OutputComparison, ExactSeesOneBitAndTheSignOfZero) {
  const auto a = record();
  auto b = record();
  b->q_ref[2] = std::nextafter(b->q_ref[2], 1.0);
  b->qd_ref[0] = -0.0;
  const auto d = compare_outputs(*a, *b, Match::kExact);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].field, "q_ref[2]");
  EXPECT_EQ(d[0].recorded, 0.3);
  EXPECT_EQ(d[1].field, "qd_ref[0]");
  EXPECT_TRUE(compare_outputs(*a, *b, Match::kTolerant).empty());
}

TEST(OutputComparison, TolerantKeepsCodesExactAndBoundsDoubles) {
  const auto a = record();
  auto b = record();
  b->m = 0.75 + 0.5 * tolerance_of("m");            // inside
  b->q_ref[0] = 0.1 + 2.0 * tolerance_of("q_ref");  // outside
  b->level = 1;
  b->fate[1] = 2;
  const auto d = compare_outputs(*a, *b, Match::kTolerant);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].field, "q_ref[0]");
  EXPECT_EQ(d[1].field, "level");
  EXPECT_EQ(d[2].field, "fate[1]");
  EXPECT_GT(tolerance_of("q_ref"), 0.0);
  EXPECT_EQ(tolerance_of("level"), 0.0);

  b = record();
  b->fate.resize(2);
  const auto sized = compare_outputs(*a, *b, Match::kTolerant);
  ASSERT_EQ(sized.size(), 1u);
  EXPECT_EQ(sized[0].field, "fate.size");
}

// limit_reasons is an output: another reason for the same `limited` is a divergence in both modes; the
// simulator's truth is an input and is not compared.
TEST(OutputComparison, LimitReasonsAreComparedTheTruthIsNot) {
  auto a = record();
  a->limited = true;
  a->limit_reasons = 1;
  auto b = record();
  b->limited = true;
  b->limit_reasons = 3;
  b->truth.resize(3);
  b->sep_region[0] = 0.2;
  b->approach_speed_mps = 0.5;
  for (const Match match : {Match::kExact, Match::kTolerant}) {
    const auto d = compare_outputs(*a, *b, match);
    ASSERT_EQ(d.size(), 1u);
    EXPECT_EQ(d[0].field, "limit_reasons");
    EXPECT_EQ(d[0].recorded, 1.0);
    EXPECT_EQ(d[0].replayed, 3.0);
  }
}

}  // namespace
}  // namespace cellguard::replay
