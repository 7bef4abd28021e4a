#pragma once

#include <memory>
#include <vector>

#include "control/cell_model.hpp"
#include "drivers/sensing/calibration_table.hpp"
#include "drivers/sensing/sensing_config.hpp"
#include "drivers/sensing/spot_processor.hpp"

// Builds the sensing chain of a cell: one calibration table per spot (its own file or the nominal table)
// and the conversion thresholds, with the minimum range taken from the detection's d_min so that the
// sensing layer and the control layer agree on what "too close to measure" means.
namespace cellguard::config {

sensing::SensingConfig make_sensing_config(const control::CellModel& cell);

// Throws ConfigError naming the spot and its calibration file when a table cannot be read.
std::vector<sensing::CalibrationTable> load_calibration_tables(const control::SpotTable& spots);

// True when both cells convert readings the same way: the same sensing thresholds and, spot by spot, the
// same calibration table (by content, not by file name). Throws ConfigError as load_calibration_tables.
bool same_sensing_chain(const control::CellModel& a, const control::CellModel& b);

// The processor is large (see SpotProcessor): built once, on the heap.
std::unique_ptr<sensing::SpotProcessor> make_spot_processor(const control::CellModel& cell);

}  // namespace cellguard::config
