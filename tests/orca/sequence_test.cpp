#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "drivers/orca/definition_schedule.hpp"
#include "drivers/orca/sequence.hpp"

namespace cellguard::orca::test {
namespace {

constexpr std::int32_t kMax = std::numeric_limits<std::int32_t>::max();
constexpr std::int32_t kMin = std::numeric_limits<std::int32_t>::min();

TEST(OrcaSequence, NewerAcrossTheWrap) {
  EXPECT_TRUE(seq_newer(1, 0));
  EXPECT_FALSE(seq_newer(0, 0));
  EXPECT_FALSE(seq_newer(0, 1));
  EXPECT_TRUE(seq_newer(kMin, kMax));
  EXPECT_FALSE(seq_newer(kMax, kMin));
  EXPECT_TRUE(seq_newer(kMin + 5, kMax - 5));
  EXPECT_EQ(seq_distance(kMax, kMin), 1);
  EXPECT_EQ(seq_next(kMax), kMin);
  EXPECT_EQ(seq_next(-1), 0);
}

TEST(OrcaDefinitionSchedule, DueAtStartThenOncePerSecond) {
  DefinitionSchedule schedule;
  EXPECT_TRUE(schedule.due(5));
  schedule.mark_sent(5);
  EXPECT_FALSE(schedule.due(5));
  EXPECT_FALSE(schedule.due(999'999 + 4));
  EXPECT_TRUE(schedule.due(1'000'005));
  schedule.mark_sent(1'000'005);
  schedule.restart();
  EXPECT_TRUE(schedule.due(1'000'006));
}

}  // namespace
}  // namespace cellguard::orca::test
