#pragma once
// The Sharp GP2Y0A02YK0F typical curve (digitised from the datasheet plot), used for spots without their own
// calibration. Part-to-part spread is about +-12 %, so it is a fallback, not a calibration.

#include <array>

#include "drivers/sensing/calibration_table.hpp"

namespace cellguard::sensing {

inline constexpr std::array<CalibrationPoint, 15> kNominalCurve{{
    {0.15, 2.80},
    {0.20, 2.50},
    {0.30, 2.00},
    {0.40, 1.55},
    {0.50, 1.24},
    {0.60, 1.05},
    {0.70, 0.905},
    {0.80, 0.82},
    {0.90, 0.70},
    {1.00, 0.66},
    {1.10, 0.60},
    {1.20, 0.55},
    {1.30, 0.50},
    {1.40, 0.455},
    {1.50, 0.435},
}};

// The nominal table built from kNominalCurve; config/calibration/nominal.yaml holds the same points.
const CalibrationTable& nominal_table();

}  // namespace cellguard::sensing
