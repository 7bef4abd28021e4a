#include "drivers/sensing/calibration_fit.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cellguard::sensing {
namespace {

// Adjacent nodes closer than this in voltage are ties (the written file keeps 10 uV); they are pooled too.
constexpr double kMinNodeStepV = 1e-4;

struct Setpoint {
  double distance_m = 0.0;  // mean of the group
  double volts = 0.0;       // mean of the group
  double weight = 0.0;      // number of pairs
  int first_line = 0;
};

struct Block {
  double weight = 0.0;
  double sum_distance = 0.0;
  double sum_volts = 0.0;
  std::size_t first = 0;  // setpoint indices [first, last]
  std::size_t last = 0;
  double volts() const { return sum_volts / weight; }
  double distance_m() const { return sum_distance / weight; }
};

std::vector<Setpoint> group_setpoints(std::span<const MeasuredPair> pairs, double bin_width_m) {
  std::vector<MeasuredPair> sorted(pairs.begin(), pairs.end());
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const MeasuredPair& a, const MeasuredPair& b) { return a.distance_m < b.distance_m; });
  std::vector<Setpoint> setpoints;
  double group_start = 0.0;
  for (const MeasuredPair& p : sorted) {
    if (setpoints.empty() || p.distance_m - group_start > bin_width_m) {
      setpoints.push_back({0.0, 0.0, 0.0, p.line});
      group_start = p.distance_m;
    }
    Setpoint& s = setpoints.back();
    s.distance_m += p.distance_m;
    s.volts += p.volts;
    s.weight += 1.0;
    s.first_line = std::min(s.first_line, p.line);
  }
  for (Setpoint& s : setpoints) {
    s.distance_m /= s.weight;
    s.volts /= s.weight;
  }
  return setpoints;
}

std::string format(double value, int decimals) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(decimals);
  out << value;
  return out.str();
}

}  // namespace

// Method: the distances are set (fixture, tape) and the voltages are measured, so voltage is the noisy
// variable: the fit is a weighted least-squares isotonic regression of the setpoints' mean voltage on
// distance, decreasing (pool-adjacent-violators). Under Gaussian voltage noise that is the maximum-likelihood
// monotone curve, and it assumes no shape: closed-form models leave several cm of error on this sensor, while
// a table whose nodes are the measured setpoints is exact there and interpolated in 1/V between them. Pooling
// is only allowed within the noise tolerance, so a real reversal (fold-back below 15 cm, a loose or faulty
// sensor, a mislabelled pair) is refused instead of being smoothed into a table that would hide it.
FitResult fit_calibration(std::span<const MeasuredPair> pairs, const FitOptions& options) {
  if (!(options.bin_width_m >= 0.0) || !(options.monotone_tolerance_v >= 0.0)) {
    throw FitError("bin width and monotone tolerance must be >= 0");
  }
  const std::vector<Setpoint> setpoints = group_setpoints(pairs, options.bin_width_m);
  if (setpoints.size() < CalibrationTable::kMinPoints) {
    throw FitError("only " + std::to_string(setpoints.size()) + " distinct distance(s) in " +
                   std::to_string(pairs.size()) + " pairs; a table needs at least " +
                   std::to_string(CalibrationTable::kMinPoints) + ", spread over the range to be calibrated");
  }

  std::vector<Block> blocks;
  for (std::size_t i = 0; i < setpoints.size(); ++i) {
    const Setpoint& s = setpoints[i];
    blocks.push_back({s.weight, s.weight * s.distance_m, s.weight * s.volts, i, i});
    while (blocks.size() >= 2 &&
           !(blocks[blocks.size() - 2].volts() - blocks.back().volts() >= kMinNodeStepV)) {
      Block top = blocks.back();
      blocks.pop_back();
      Block& below = blocks.back();
      below.weight += top.weight;
      below.sum_distance += top.sum_distance;
      below.sum_volts += top.sum_volts;
      below.last = top.last;
    }
  }

  for (const Block& b : blocks) {
    for (std::size_t i = b.first; i <= b.last; ++i) {
      const double deviation = setpoints[i].volts - b.volts();
      if (std::abs(deviation) > options.monotone_tolerance_v) {
        const Setpoint& near = setpoints[b.first];
        const Setpoint& far = setpoints[b.last];
        throw FitError("voltages between " + format(near.distance_m, 3) + " m (line " +
                       std::to_string(near.first_line) + ") and " + format(far.distance_m, 3) + " m (line " +
                       std::to_string(far.first_line) + ") are not monotone: the mean " +
                       format(setpoints[i].volts, 3) + " V at " + format(setpoints[i].distance_m, 3) +
                       " m is " + format(std::abs(deviation), 3) +
                       " V off the best monotone fit (tolerance " + format(options.monotone_tolerance_v, 3) +
                       " V); voltage must fall as distance grows (fold-back below 15 cm? wrong pair?)");
      }
    }
  }
  if (blocks.size() < CalibrationTable::kMinPoints) {
    throw FitError("only " + std::to_string(blocks.size()) + " table nodes remain after pooling " +
                   std::to_string(setpoints.size()) +
                   " distances whose voltages do not fall monotonically; " + "a table needs at least " +
                   std::to_string(CalibrationTable::kMinPoints) +
                   " (measure more samples per distance, or farther apart at long range)");
  }
  if (blocks.size() > CalibrationTable::kMaxPoints) {
    throw FitError(std::to_string(blocks.size()) + " table nodes, more than the " +
                   std::to_string(CalibrationTable::kMaxPoints) + " supported; use a wider bin");
  }

  std::vector<CalibrationPoint> nodes;
  nodes.reserve(blocks.size());
  for (const Block& b : blocks) {
    nodes.push_back({b.distance_m(), b.volts()});
  }
  if (const auto defect = find_table_defect(nodes)) {
    throw FitError("fitted table refused: " + defect->field + ": " + defect->message);
  }

  FitResult result{CalibrationTable{nodes}, {}, 0.0, 0.0, setpoints.size(), setpoints.size() - blocks.size()};
  double sum_squares = 0.0;
  for (const MeasuredPair& p : pairs) {
    PairResidual r{p, result.table.distance_at(p.volts) - p.distance_m,
                   p.volts - result.table.volts_at(p.distance_m)};
    sum_squares += r.distance_residual_m * r.distance_residual_m;
    result.max_abs_residual_m = std::max(result.max_abs_residual_m, std::abs(r.distance_residual_m));
    result.residuals.push_back(r);
  }
  result.rms_residual_m = std::sqrt(sum_squares / static_cast<double>(pairs.size()));
  return result;
}

}  // namespace cellguard::sensing
