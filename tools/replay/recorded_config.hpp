#pragma once
// The controller configuration of a log's recorded files (the header's, or a reload's snapshot), loaded
// from the text the log holds rather than from what the files hold now.

#include <memory>
#include <string_view>

namespace cellguard::control {
struct ControllerConfig;
}

namespace cellguard::replay {

// A file that holds `text` now is read as it is; otherwise `text` is written to a hidden file beside it
// (so that the paths it names, relative to it, resolve as they did), read, and removed. Files that the
// configuration names in turn are read as they are now. Throws std::runtime_error (the folder cannot be
// written) or config::ConfigError.
std::unique_ptr<control::ControllerConfig> load_recorded_config(std::string_view config_path,
                                                                std::string_view config_text,
                                                                std::string_view scenario_path,
                                                                std::string_view scenario_text);

}  // namespace cellguard::replay
