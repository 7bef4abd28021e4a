#pragma once
// Where the view's frames come from: the running daemon's status (with the measured joints and the task
// phase, which the status does not carry) or one recorded cycle of a log.
#include <array>
#include <string>

#include "control/cell_model.hpp"
#include "daemon/supervisor/daemon_status.hpp"
#include "daemon/view/view_frame.hpp"
#include "drivers/cyclelog/log_samples.hpp"

namespace cellguard::view {

ViewFrame frame_from_status(const supervisor::DaemonStatus& status, const std::array<double, 6>& q,
                            const std::string& phase, double time_s);

// The spots' ids and links from the cell model (table order); expected ranges are not in the log (NaN).
ViewFrame frame_from_record(const cyclelog::CycleRecord& record, const control::CellModel& cell);

}  // namespace cellguard::view
