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

// What converts a cell's readings: its sensing thresholds and, spot by spot, the calibration table as read
// from its file (by content: a table rewritten in place under the same name is a different chain).
struct SensingChain {
  sensing::SensingConfig config;
  std::vector<sensing::CalibrationTable> tables;
};

// Throws ConfigError as load_calibration_tables.
SensingChain load_sensing_chain(const control::CellModel& cell);

bool same_sensing_chain(const SensingChain& a, const SensingChain& b) noexcept;

// The processor is large (see SpotProcessor): built once, on the heap.
std::unique_ptr<sensing::SpotProcessor> make_spot_processor(const SensingChain& chain);
std::unique_ptr<sensing::SpotProcessor> make_spot_processor(const control::CellModel& cell);

}  // namespace cellguard::config
