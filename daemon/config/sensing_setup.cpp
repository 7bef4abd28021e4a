#include "daemon/config/sensing_setup.hpp"

#include "daemon/config/yaml_reader.hpp"
#include "drivers/sensing/calibration_yaml.hpp"
#include "drivers/sensing/nominal_curve.hpp"

namespace cellguard::config {

sensing::SensingConfig make_sensing_config(const control::CellModel& cell) {
  sensing::SensingConfig config;
  config.spot_count = cell.spots.spots.size();
  config.min_range_m = cell.detection.d_min;
  config.max_range_m = cell.detection.max_range;
  config.range_noise_v = cell.detection.range_noise_v;
  config.calibration_error = cell.detection.calibration_error;
  return config;
}

std::vector<sensing::CalibrationTable> load_calibration_tables(const control::SpotTable& spots) {
  std::vector<sensing::CalibrationTable> tables;
  tables.reserve(spots.spots.size());
  for (const control::Spot& spot : spots.spots) {
    if (spot.calibration.empty()) {
      tables.push_back(sensing::nominal_table());
      continue;
    }
    try {
      tables.push_back(sensing::load_calibration_file(spot.calibration).table);
    } catch (const sensing::CalibrationFileError& e) {
      throw ConfigError("spot " + std::to_string(spot.id) + ": calibration: " + e.what());
    }
  }
  return tables;
}

std::unique_ptr<sensing::SpotProcessor> make_spot_processor(const control::CellModel& cell) {
  const auto tables = load_calibration_tables(cell.spots);
  try {
    return std::make_unique<sensing::SpotProcessor>(make_sensing_config(cell), tables);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("sensing: ") + e.what());
  }
}

}  // namespace cellguard::config
