#pragma once

// The header every log starts with (docs/log-format.md): build information, the configuration and scenario
// files verbatim, the spot table and the task-release thresholds, so that a log explains itself and can be
// replayed without the files it came from.
#include <cstdint>
#include <memory>
#include <string>

#include "control/safety_controller.hpp"
#include "drivers/cyclelog/log_samples.hpp"

namespace cellguard::runtime {

struct LogHeaderSources {
  cyclelog::LogSource source = cyclelog::LogSource::kDaemon;
  std::string config_path;
  std::string scenario_path;  // empty for the real cell
  std::uint64_t seed = 0;
  double start_time_s = 0.0;
  // Stamp the header with the wall clock. Off for offline simulation, whose logs must be bit-identical
  // for the same inputs (start_unix_ns is then 0).
  bool wall_clock = true;
};

// Reads the files (set-up time; throws std::runtime_error naming a file that cannot be read or is too large
// for the header). The header is large (the texts are inline): it lives on the heap.
std::unique_ptr<cyclelog::LogHeader> make_log_header(const control::ControllerConfig& config,
                                                     const LogHeaderSources& sources);

// The files of a reload, read as the header reads them (throws std::runtime_error the same way).
std::unique_ptr<cyclelog::ConfigSnapshot> make_config_snapshot(std::int64_t config_version, double t_s,
                                                               const LogHeaderSources& sources);

}  // namespace cellguard::runtime
