#include "drivers/sensing/calibration_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/sensing/calibration_yaml.hpp"
#include "drivers/sensing/nominal_curve.hpp"
#include "tests/sensing/sharp_signal.hpp"

namespace cellguard::sensing {
namespace {

// A spot 7 % more sensitive than nominal, as part-to-part spread allows.
double true_volts(double distance_m) { return 1.07 * nominal_table().volts_at(distance_m); }

// samples pairs at each distance from first_m in steps of step_m, with uniform noise of +-noise_v.
std::vector<MeasuredPair> measure(double first_m, double step_m, int distances, int samples, double noise_v) {
  testing::Lcg noise(42);
  std::vector<MeasuredPair> pairs;
  int line = 1;
  for (int k = 0; k < distances; ++k) {
    const double d = first_m + step_m * k;
    for (int s = 0; s < samples; ++s) {
      pairs.push_back({d, true_volts(d) + noise_v * noise.next(), ++line});
    }
  }
  return pairs;
}

std::string fit_error(const std::vector<MeasuredPair>& pairs) {
  try {
    (void)fit_calibration(pairs);
  } catch (const FitError& e) {
    return e.what();
  }
  return "";
}

TEST(SensingCalibrationFit, RecoversTheCurveFromNoisyData) {
  const auto pairs = measure(0.20, 0.05, 13, 8, 0.005);
  const FitResult fit = fit_calibration(pairs);
  EXPECT_EQ(fit.table.size(), 13u);
  EXPECT_EQ(fit.pooled_setpoints, 0u);
  EXPECT_DOUBLE_EQ(fit.table.near_distance_m(), 0.20);
  EXPECT_NEAR(fit.table.far_distance_m(), 0.80, 1e-12);
  // Between and at the nodes, the fitted table reads the true curve within 5 mm; the nominal table, 7 % off,
  // would be several centimetres out.
  double worst = 0.0;
  for (double d = 0.20; d <= 0.80 + 1e-9; d += 0.01) {
    worst = std::max(worst, std::abs(fit.table.distance_at(true_volts(d)) - d));
  }
  EXPECT_LT(worst, 0.005);
  EXPECT_GT(std::abs(nominal_table().distance_at(true_volts(0.6)) - 0.6), 0.03);

  ASSERT_EQ(fit.residuals.size(), pairs.size());
  EXPECT_GT(fit.rms_residual_m, 0.0);
  EXPECT_LT(fit.rms_residual_m, 0.005);
  EXPECT_GE(fit.max_abs_residual_m, fit.rms_residual_m);
  EXPECT_EQ(fit.residuals[5].pair.line, pairs[5].line);
  EXPECT_NEAR(fit.residuals[5].volts_residual_v, pairs[5].volts - fit.table.volts_at(pairs[5].distance_m),
              1e-12);
}

TEST(SensingCalibrationFit, InputOrderDoesNotMatter) {
  auto pairs = measure(0.20, 0.05, 13, 3, 0.002);
  const FitResult forward = fit_calibration(pairs);
  std::reverse(pairs.begin(), pairs.end());
  const FitResult backward = fit_calibration(pairs);
  ASSERT_EQ(forward.table.size(), backward.table.size());
  for (std::size_t i = 0; i < forward.table.size(); ++i) {
    EXPECT_NEAR(forward.table.point(i).volts, backward.table.point(i).volts, 1e-12);
  }
}

TEST(SensingCalibrationFit, RefusesFoldBackData) {
  auto pairs = measure(0.20, 0.05, 13, 4, 0.002);
  // Below 15 cm the output falls again: 10 cm reads lower than 15 cm.
  pairs.push_back({0.10, 2.30, 100});
  pairs.push_back({0.15, 2.95, 101});
  const std::string error = fit_error(pairs);
  EXPECT_NE(error.find("not monotone"), std::string::npos) << error;
  EXPECT_NE(error.find("0.100 m (line 100)"), std::string::npos) << error;
}

TEST(SensingCalibrationFit, RefusesAReversalLargerThanNoise) {
  auto pairs = measure(0.20, 0.05, 13, 1, 0.0);
  pairs[6].volts = pairs[4].volts + 0.05;  // 0.50 m reads higher than 0.40 m
  EXPECT_NE(fit_error(pairs).find("not monotone"), std::string::npos);
}

TEST(SensingCalibrationFit, PoolsAReversalWithinNoise) {
  auto pairs = measure(0.20, 0.05, 12, 1, 0.0);   // 0.20 .. 0.75
  pairs.push_back({0.78, true_volts(0.79), 90});  // two close setpoints whose means cross by a few mV
  pairs.push_back({0.79, true_volts(0.78), 91});
  pairs.push_back({0.85, true_volts(0.85), 92});
  const FitResult fit = fit_calibration(pairs);
  EXPECT_EQ(fit.setpoints, 15u);
  EXPECT_EQ(fit.pooled_setpoints, 1u);
  EXPECT_EQ(fit.table.size(), 14u);
  EXPECT_NEAR(fit.table.point(12).distance_m, 0.785, 1e-12);
}

TEST(SensingCalibrationFit, RefusesTooFewDistances) {
  const std::string error = fit_error(measure(0.20, 0.05, 9, 20, 0.002));
  EXPECT_NE(error.find("only 9 distinct distance"), std::string::npos) << error;
  EXPECT_NE(fit_error({}).find("only 0"), std::string::npos);
}

TEST(SensingCalibrationFit, GroupsSamplesWithinTheBinWidth) {
  auto pairs = measure(0.20, 0.05, 12, 1, 0.0);
  pairs.push_back({0.402, true_volts(0.402), 80});  // the same setpoint as 0.40 m, re-measured
  FitResult fit = fit_calibration(pairs);
  EXPECT_EQ(fit.setpoints, 12u);
  FitOptions narrow;
  narrow.bin_width_m = 0.001;
  EXPECT_EQ(fit_calibration(pairs, narrow).setpoints, 13u);
}

TEST(SensingCalibrationFit, ExampleTableIsTheFitOfTheExamplePairs) {
  const std::string dir = std::string(CELLGUARD_SOURCE_DIR) + "/config/calibration/";
  std::ifstream in(dir + "spot-07-pairs.csv");
  ASSERT_TRUE(in.good());
  const FitResult fit = fit_calibration(parse_pairs_csv(in, "spot-07-pairs.csv"));
  const CalibrationFile file = load_calibration_file(dir + "spot-07.yaml");
  ASSERT_EQ(file.table.size(), fit.table.size());
  for (std::size_t i = 0; i < fit.table.size(); ++i) {
    EXPECT_NEAR(file.table.point(i).distance_m, fit.table.point(i).distance_m, 5.1e-5) << i;
    EXPECT_NEAR(file.table.point(i).volts, fit.table.point(i).volts, 5.1e-6) << i;
  }
}

}  // namespace
}  // namespace cellguard::sensing
