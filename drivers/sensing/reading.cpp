#include "drivers/sensing/reading.hpp"

namespace cellguard::sensing {

const char* to_string(SpotStatus status) noexcept {
  switch (status) {
    case SpotStatus::kValid:
      return "valid";
    case SpotStatus::kNothingInRange:
      return "nothing in range";
    case SpotStatus::kMinRange:
      return "inside minimum range";
    case SpotStatus::kFault:
      return "fault";
  }
  return "unknown";
}

const char* to_string(SpotReason reason) noexcept {
  switch (reason) {
    case SpotReason::kNone:
      return "none";
    case SpotReason::kBeyondMaxRange:
      return "beyond maximum range";
    case SpotReason::kFoldBack:
      return "fold-back zone";
    case SpotReason::kImplausibleJump:
      return "implausible near-to-far jump";
    case SpotReason::kNotReady:
      return "not ready";
    case SpotReason::kNotANumber:
      return "not a number";
    case SpotReason::kOpenWire:
      return "open wire";
    case SpotReason::kSaturated:
      return "saturated";
    case SpotReason::kStuck:
      return "stuck channel";
    case SpotReason::kBadInput:
      return "bad input";
  }
  return "unknown";
}

}  // namespace cellguard::sensing
