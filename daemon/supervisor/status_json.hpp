#pragma once

#include <nlohmann/json_fwd.hpp>
#include <stdexcept>

#include "daemon/supervisor/daemon_status.hpp"

// The JSON form of DaemonStatus (schema "cellguard-status/1", described in daemon/supervisor/README.md).
// Non-finite numbers are written as null and read back as NaN.
namespace cellguard::supervisor {

inline constexpr const char* kStatusSchema = "cellguard-status/1";

// A status document that is not of the schema: names the member, e.g. "link.state: missing".
class StatusFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

nlohmann::json status_to_json(const DaemonStatus& status);
// A spot's expected range as the status writes it: metres, "none" when the model expects nothing within
// range (+inf), null without a model (NaN; detection.mode: paper).
nlohmann::json expected_range_to_json(double expected_m);
DaemonStatus status_from_json(const nlohmann::json& json);  // throws StatusFormatError

}  // namespace cellguard::supervisor
