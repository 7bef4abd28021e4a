#pragma once
// Fitting a spot's calibration table from measured (distance, voltage) pairs; used by `cellguard calibrate`.

#include <span>
#include <stdexcept>
#include <vector>

#include "drivers/sensing/calibration_pairs_csv.hpp"
#include "drivers/sensing/calibration_table.hpp"

namespace cellguard::sensing {

struct FitOptions {
  // Pairs whose distances lie within this of the first distance of a group are one setpoint (one table node).
  double bin_width_m = 0.005;
  // Largest deviation of a setpoint's mean voltage from the monotone fit that is still put down to noise.
  // A larger one means the data is not monotone (fold-back, a fault, a wrong pair) and is refused.
  double monotone_tolerance_v = 0.02;
};

// Residual of one measured pair against the fitted table.
struct PairResidual {
  MeasuredPair pair;
  double distance_residual_m = 0.0;  // table.distance_at(volts) - distance: the error a reading would have
  double volts_residual_v = 0.0;     // volts - table.volts_at(distance)
};

struct FitResult {
  CalibrationTable table;
  std::vector<PairResidual> residuals;  // in input order
  double rms_residual_m = 0.0;
  double max_abs_residual_m = 0.0;
  std::size_t setpoints = 0;         // distinct distances found
  std::size_t pooled_setpoints = 0;  // setpoints merged with a neighbour because of noise
};

// Data that cannot give a valid table; what() says why and names the distances and input lines concerned.
class FitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws FitError.
FitResult fit_calibration(std::span<const MeasuredPair> pairs, const FitOptions& options = {});

}  // namespace cellguard::sensing
