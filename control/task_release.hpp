#pragma once

#include "control/cycle.hpp"

// Task release (paper Sec. IV-B2/3): the smoothing factors m (19) and f (21) from CDF_n, and the danger level
// of Table I.
namespace cellguard::control {

// Eqs. (19)/(21): 1 up to threshold (1 - epsilon), 0 from threshold (1 + epsilon), a half sine in between
// (continuous, monotonically decreasing). epsilon <= 0 gives a step at the threshold. A CDF_n that is not a
// number releases the task (0): never "no danger".
double release_factor(double cdf_n, double threshold, double epsilon) noexcept;

// Table I with the transition bands assigned to the more dangerous side: kHigh when m < 1 (the position
// task is being released), kMedium when m == 1 and f < 1, kLow when m == f == 1; kStop while a safety
// override is active.
DangerLevel classify_danger(double m, double f, bool override_active) noexcept;

}  // namespace cellguard::control
