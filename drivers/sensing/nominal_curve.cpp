#include "drivers/sensing/nominal_curve.hpp"

namespace cellguard::sensing {

const CalibrationTable& nominal_table() {
  static const CalibrationTable table{kNominalCurve};
  return table;
}

}  // namespace cellguard::sensing
