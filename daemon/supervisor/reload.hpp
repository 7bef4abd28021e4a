#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/config/cell_config.hpp"
#include "daemon/supervisor/reload_outcome.hpp"

// Configuration reload: load and validate the new files, refuse changes that only a restart can apply,
// and hand back the new configuration for the caller to swap in. Nothing here touches the running
// configuration; the caller swaps only when the outcome is applied.
namespace cellguard::supervisor {

// Which changes need a restart. Key paths as in yaml_compare.hpp.
struct RestartPolicy {
  // In the main file: the robot model, the spot table file, the network link and the DAQ.
  // In the main file: the robot model, the spot table file, the whole `daemon:` section (threads, link,
  // DAQ, control socket, recorder, watchdog: all set up once at start) and the control period.
  std::vector<std::string> main_keys{"robot", "spots", "daemon", "controller.period"};
  // In the spot table file: the number of spots and their channels.
  std::vector<std::string> spot_table_keys{"spots[*].channel"};
  // The robot model file itself, even under the same name.
  bool robot_model_contents = true;
};

// The documents a configuration was read from, kept with it so that a later reload can be compared
// with what is running (the files on disk may have changed since).
struct ConfigSource {
  std::string path;
  YAML::Node document;  // the main file
  std::string spots_path;
  YAML::Node spot_table;
  std::string urdf_path;
  std::uint64_t urdf_hash = 0;  // of the robot model file's bytes
  std::string fingerprint;      // 16 hex digits over every file read (main, URDF, spot table, calibration)
};

struct LoadedConfig {
  std::shared_ptr<const config::CellConfig> cell;
  ConfigSource source;
};

// load_cell_config() and the documents it was read from. Throws config::ConfigError.
LoadedConfig load_config(const std::string& path);

// applied (with the list of changes) or rejected naming the first restart-only change.
ReloadOutcome check_restart_only(const ConfigSource& running, const ConfigSource& candidate,
                                 const RestartPolicy& policy);

struct ReloadAttempt {
  ReloadOutcome outcome;
  std::optional<LoadedConfig> candidate;  // set only when the outcome is applied
};

// More validation of a candidate before it is compared (e.g. loading the `controller:` and `daemon:`
// sections of candidate.source.path); throws config::ConfigError to reject it.
using CandidateCheck = std::function<void(const LoadedConfig& candidate)>;

// Loads `path` (empty: the running configuration's file), validates it (load_config, then `check`) and
// compares it with `running`. An invalid file or a restart-only change gives a rejected outcome with the
// reason; never throws for a bad configuration.
ReloadAttempt attempt_reload(const LoadedConfig& running, const RestartPolicy& policy = {},
                             const std::string& path = {}, const CandidateCheck& check = {});

}  // namespace cellguard::supervisor
