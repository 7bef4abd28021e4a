#include "drivers/daq/range_selection.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "fake_comedi.hpp"

namespace cellguard::daq::test {
namespace {

TEST(DaqRangeSelection, SharpSpanPicksZeroToFiveVoltsOnThePci6071e) {
  EXPECT_EQ(smallest_covering_range(pci6071e_ranges(), 0.0, 3.0), 10U);
  // The worst-case sensor peak (3.2 V) still fits 0..5 V.
  EXPECT_EQ(smallest_covering_range(pci6071e_ranges(), 0.0, 3.2), 10U);
}

TEST(DaqRangeSelection, NarrowestContainingRangeWins) {
  const auto ranges = pci6071e_ranges();
  EXPECT_EQ(smallest_covering_range(ranges, 0.0, 1.5), 11U);   // 0..2
  EXPECT_EQ(smallest_covering_range(ranges, 0.0, 6.0), 9U);    // 0..10, not +-10
  EXPECT_EQ(smallest_covering_range(ranges, -3.0, 3.0), 1U);   // +-5
  EXPECT_EQ(smallest_covering_range(ranges, 0.0, 12.0), 8U);   // only 0..20 reaches 12 V
  EXPECT_EQ(smallest_covering_range(ranges, 0.0, 0.08), 15U);  // 0..0.1
  // +-0.05 and 0..0.1 are equally wide (the same resolution): the lower index wins.
  EXPECT_EQ(smallest_covering_range(ranges, 0.0, 0.05), 7U);
}

TEST(DaqRangeSelection, BipolarBoardFallsBackToPlusMinusFive) {
  const std::vector<AnalogRange> bipolar{{-10, 10}, {-5, 5}, {-2.5, 2.5}};
  EXPECT_EQ(smallest_covering_range(bipolar, 0.0, 3.0), 1U);
}

TEST(DaqRangeSelection, NoneWhenNothingContainsTheSpan) {
  const auto ranges = pci6071e_ranges();
  EXPECT_FALSE(smallest_covering_range(ranges, -12.0, 0.0));
  EXPECT_FALSE(smallest_covering_range(ranges, 0.0, 25.0));
  EXPECT_FALSE(smallest_covering_range({}, 0.0, 3.0));
  EXPECT_FALSE(smallest_covering_range(ranges, std::numeric_limits<double>::quiet_NaN(), 3.0));
}

TEST(DaqRangeSelection, IgnoresRangesInOtherUnits) {
  const std::vector<AnalogRange> ranges{{0, 4, 1 /* mA */}, {0, 10, comedi::kUnitVolt}};
  EXPECT_EQ(smallest_covering_range(ranges, 0.0, 3.0), 1U);
}

TEST(DaqRangeSelection, TieTakesTheLowestIndex) {
  const std::vector<AnalogRange> ranges{{-1, 4}, {0, 5}};
  EXPECT_EQ(smallest_covering_range(ranges, 0.0, 3.0), 0U);
}

}  // namespace
}  // namespace cellguard::daq::test
