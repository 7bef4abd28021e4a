#pragma once

// The supervisor's logger: cellguardd's main makes it and passes it in (DaemonOptions::logger); the
// Daemon hands it to the parts that log (the control socket, sd_notify). Only the supervisor and the
// set-up log: the real-time threads never do (they count, and the supervisor reports the counts).
#include <memory>

namespace spdlog {
class logger;
}

namespace cellguard::runtime {

// "cellguardd": to the journal (with each line's priority) when started by systemd (JOURNAL_STREAM set),
// else to standard error. Not registered in spdlog's registry: whoever needs it is given it.
std::shared_ptr<spdlog::logger> make_daemon_logger();

}  // namespace cellguard::runtime
