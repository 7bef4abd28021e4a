#include "daemon/config/sensing_setup.hpp"

#include <optional>
#include <utility>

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
    std::optional<sensing::CalibrationFile> file;
    try {
      file.emplace(sensing::load_calibration_file(spot.calibration));
    } catch (const sensing::CalibrationFileError& e) {
      throw ConfigError("spot " + std::to_string(spot.id) + ": calibration: " + e.what());
    }
    // A table made for another spot would convert this spot's voltages with someone else's curve.
    if (file->spot && *file->spot != spot.id) {
      throw ConfigError("spot " + std::to_string(spot.id) + ": calibration: " + spot.calibration +
                        " is the table of spot " + std::to_string(*file->spot) +
                        " (its 'spot:'), not of spot " + std::to_string(spot.id));
    }
    tables.push_back(std::move(file->table));
  }
  return tables;
}

SensingChain load_sensing_chain(const control::CellModel& cell) {
  return {make_sensing_config(cell), load_calibration_tables(cell.spots)};
}

bool same_sensing_chain(const SensingChain& a, const SensingChain& b) noexcept {
  if (!(a.config == b.config) || a.tables.size() != b.tables.size()) return false;
  for (std::size_t i = 0; i < a.tables.size(); ++i) {
    const sensing::CalibrationTable& ta = a.tables[i];
    const sensing::CalibrationTable& tb = b.tables[i];
    if (ta.size() != tb.size()) return false;
    for (std::size_t k = 0; k < ta.size(); ++k) {
      const sensing::CalibrationPoint p = ta.point(k);
      const sensing::CalibrationPoint q = tb.point(k);
      if (p.distance_m != q.distance_m || p.volts != q.volts) return false;
    }
  }
  return true;
}

std::unique_ptr<sensing::SpotProcessor> make_spot_processor(const SensingChain& chain) {
  try {
    return std::make_unique<sensing::SpotProcessor>(chain.config, chain.tables);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("sensing: ") + e.what());
  }
}

std::unique_ptr<sensing::SpotProcessor> make_spot_processor(const control::CellModel& cell) {
  return make_spot_processor(load_sensing_chain(cell));
}

}  // namespace cellguard::config
