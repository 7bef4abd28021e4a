#pragma once

#include <array>
#include <string>
#include <vector>

#include "control/robot_model.hpp"
#include "control/spot_geometry.hpp"

// What the placement hands on: the confidence of a detection figure and the chosen spots as a spot table.
namespace cellguard::placement {

// The exact (Clopper-Pearson) two-sided interval of a binomial proportion: `detected` of `samples` at
// confidence `level` (0.95: the 95 % interval).
std::array<double, 2> clopper_pearson(int detected, int samples, double level = 0.95);

// A spot table (format cellguard-spots/1) as config/spots/ holds it; `header` lines become comments at the
// top. The first `kept` spots keep their ids, channels and calibrations (a table being extended); the others
// get the next ids and channels after the largest kept ones (1.. and 0.. without kept spots; past 64, the
// next board: `device: 1`) and the nominal
// calibration.
std::string spot_table_yaml(const control::RobotModel& robot, const std::vector<control::Spot>& spots,
                            const std::vector<std::string>& header, std::size_t kept = 0);

}  // namespace cellguard::placement
