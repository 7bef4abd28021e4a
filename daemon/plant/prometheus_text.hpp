#pragma once
// The daemon's status as Prometheus text metrics (exposition format 0.0.4): what a plant's monitoring
// scrapes. Enumerations are one-hot gauges with the value as a label (cellguard_danger_level{level="high"}
// 1), counters end in _total, durations in _seconds, distances in _meters; unknown values are NaN.

#include <string>

#include "daemon/supervisor/daemon_status.hpp"

namespace cellguard::plant {

[[nodiscard]] std::string prometheus_text(const supervisor::DaemonStatus& status);

}  // namespace cellguard::plant
