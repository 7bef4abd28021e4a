#pragma once

#include <string>

#include "control/spot_geometry.hpp"
#include "daemon/config/daemon_config.hpp"

// Whether the boards of daemon.daq, as wired (daq.reference, daq.devices), can read the spot table.
namespace cellguard::config {

// Throws ConfigError("<config_path>: spot ID (position P of the spot table): <key>: why") when a spot sits on
// a board that daq.devices does not list, on a channel the wiring does not have (32 differential, 64
// single-ended inputs per board), or beyond the inputs of its board. With scan_order (the Comedi source,
// which scans the boards' channel lists side by side), the lists must also name the spots' channels in
// the order of the spot table.
void check_spot_wiring(const control::SpotTable& table, const DaqSettings& daq,
                       const std::string& config_path, bool scan_order);

// The spots all boards of this wiring read together: boards x 32 differential, boards x 64 single-ended.
[[nodiscard]] std::size_t spot_capacity(const DaqSettings& daq);

}  // namespace cellguard::config
