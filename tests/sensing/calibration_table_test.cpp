#include "drivers/sensing/calibration_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "drivers/sensing/adc.hpp"
#include "drivers/sensing/nominal_curve.hpp"

namespace cellguard::sensing {
namespace {

// The typical curve as printed in the sensor reference, typed again here so that a slip in kNominalCurve
// shows.
struct ReferencePoint {
  double cm;
  double volts;
};
constexpr ReferencePoint kReference[] = {{15, 2.80},  {20, 2.50},  {30, 2.00},  {40, 1.55},   {50, 1.24},
                                         {60, 1.05},  {70, 0.905}, {80, 0.82},  {90, 0.70},   {100, 0.66},
                                         {110, 0.60}, {120, 0.55}, {130, 0.50}, {140, 0.455}, {150, 0.435}};

std::vector<CalibrationPoint> ten_points() {
  std::vector<CalibrationPoint> points;
  for (int i = 0; i < 10; ++i) {
    points.push_back({0.2 + 0.1 * i, 2.5 / (1.0 + 0.5 * i)});
  }
  return points;
}

TEST(SensingCalibrationTable, NominalTableReproducesTheReferenceCurve) {
  const CalibrationTable& table = nominal_table();
  ASSERT_EQ(table.size(), std::size(kReference));
  for (const ReferencePoint& p : kReference) {
    EXPECT_NEAR(table.distance_at(p.volts), p.cm / 100.0, 1e-9) << p.cm << " cm";
    EXPECT_NEAR(table.volts_at(p.cm / 100.0), p.volts, 1e-9) << p.cm << " cm";
  }
}

TEST(SensingCalibrationTable, InterpolatesLinearlyInInverseVoltage) {
  const CalibrationTable& table = nominal_table();
  // Halfway in 1/V between 40 cm (1.55 V) and 50 cm (1.24 V) is 45 cm; halfway in V would give about 44 cm.
  const double v = 2.0 / (1.0 / 1.55 + 1.0 / 1.24);
  EXPECT_NEAR(table.distance_at(v), 0.45, 1e-12);
  EXPECT_GT(std::abs(table.distance_at((1.55 + 1.24) / 2.0) - 0.45), 0.004);
  EXPECT_NEAR(table.volts_at(0.45), v, 1e-12);
}

TEST(SensingCalibrationTable, DistanceFallsMonotonicallyWithVoltage) {
  const CalibrationTable& table = nominal_table();
  double previous = table.distance_at(3.0);
  for (double v = 3.0; v > 0.3; v -= 0.001) {
    const double d = table.distance_at(v);
    EXPECT_GE(d, previous) << v;
    previous = d;
  }
}

TEST(SensingCalibrationTable, QuantisedCountsRecoverTheReferenceDistances) {
  // What the DAQ delivers: each reference voltage quantised to 12 bit on 0..5 V. At 150 cm one code is about
  // 4 mm (3 mV/cm), so 5 mm bounds the error over the whole curve.
  const AdcRange range;
  for (const ReferencePoint& p : kReference) {
    const auto code = static_cast<std::uint16_t>(std::lround(p.volts / 5.0 * 4095.0));
    EXPECT_NEAR(nominal_table().distance_at(counts_to_volts(code, range)), p.cm / 100.0, 0.005) << p.cm;
  }
}

TEST(SensingCalibrationTable, ClampsOutsideTheTable) {
  const CalibrationTable& table = nominal_table();
  EXPECT_DOUBLE_EQ(table.distance_at(4.0), 0.15);
  EXPECT_DOUBLE_EQ(table.distance_at(0.2), 1.50);
  EXPECT_DOUBLE_EQ(table.near_volts(), 2.80);
  EXPECT_DOUBLE_EQ(table.far_volts(), 0.435);
}

TEST(SensingCalibrationTable, AcceptsTenPoints) {
  const auto points = ten_points();
  EXPECT_FALSE(find_table_defect(points).has_value());
  EXPECT_NO_THROW(CalibrationTable{points});
}

TEST(SensingCalibrationTable, RefusesFewerThanTenPoints) {
  auto points = ten_points();
  points.pop_back();
  const auto defect = find_table_defect(points);
  ASSERT_TRUE(defect.has_value());
  EXPECT_FALSE(defect->index.has_value());
  EXPECT_EQ(defect->field, "points");
  EXPECT_THROW(CalibrationTable{points}, std::invalid_argument);
}

TEST(SensingCalibrationTable, RefusesANonMonotoneTable) {
  auto points = ten_points();
  points[6].volts = points[4].volts;  // rises after point 5
  const auto defect = find_table_defect(points);
  ASSERT_TRUE(defect.has_value());
  EXPECT_EQ(defect->index, 6u);
  EXPECT_EQ(defect->field, "volts");
  EXPECT_NE(defect->message.find("not monotone"), std::string::npos) << defect->message;
}

TEST(SensingCalibrationTable, RefusesDistancesOutOfOrder) {
  auto points = ten_points();
  points[3].distance_m = points[2].distance_m;
  const auto defect = find_table_defect(points);
  ASSERT_TRUE(defect.has_value());
  EXPECT_EQ(defect->index, 3u);
  EXPECT_EQ(defect->field, "distance_m");
}

TEST(SensingCalibrationTable, RefusesBadValues) {
  const double bad_volts[] = {0.0, -1.0, 6.0, std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::infinity()};
  for (const double v : bad_volts) {
    auto points = ten_points();
    points[0].volts = v;
    const auto defect = find_table_defect(points);
    ASSERT_TRUE(defect.has_value()) << v;
    EXPECT_EQ(defect->index, 0u);
    EXPECT_EQ(defect->field, "volts");
  }
  auto points = ten_points();
  points[9].distance_m = 20.0;  // centimetres by mistake
  const auto defect = find_table_defect(points);
  ASSERT_TRUE(defect.has_value());
  EXPECT_EQ(defect->index, 9u);
  EXPECT_EQ(defect->field, "distance_m");
}

}  // namespace
}  // namespace cellguard::sensing
