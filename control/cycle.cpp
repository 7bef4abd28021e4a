#include "control/cycle.hpp"

#include <cstring>

namespace cellguard::control {

void limit_reasons_text(std::uint8_t reasons, char* out, std::size_t size) noexcept {
  if (size == 0) return;
  out[0] = '\0';
  const auto append = [&](const char* name) {
    const std::size_t used = std::strlen(out);
    const std::size_t need = (used > 0 ? 1 : 0) + std::strlen(name);
    if (used + need + 1 > size) return;
    if (used > 0) std::strcat(out, ",");
    std::strcat(out, name);
  };
  if (reasons & kLimitJoints) append("joints");
  if (reasons & kLimitPresence) append("presence");
}

const char* to_string(DangerLevel level) noexcept {
  switch (level) {
    case DangerLevel::kLow:
      return "low";
    case DangerLevel::kMedium:
      return "medium";
    case DangerLevel::kHigh:
      return "high";
    case DangerLevel::kStop:
      return "stop";
    case DangerLevel::kWaiting:
      return "waiting";
  }
  return "unknown";
}

const char* to_string(OverrideReason reason) noexcept {
  switch (reason) {
    case OverrideReason::kNone:
      return "none";
    case OverrideReason::kSpotFault:
      return "spot_fault";
    case OverrideReason::kSensorStale:
      return "sensor_stale";
    case OverrideReason::kMinimumRange:
      return "minimum_range";
    case OverrideReason::kRobotStale:
      return "robot_stale";
    case OverrideReason::kDeadlineOverrun:
      return "deadline_overrun";
    case OverrideReason::kInvalidInput:
      return "invalid_input";
    case OverrideReason::kSensingNotReady:
      return "sensing_not_ready";
  }
  return "unknown";
}

const char* to_string(TaskPhase phase) noexcept {
  switch (phase) {
    case TaskPhase::kApproach:
      return "approach";
    case TaskPhase::kRunning:
      return "running";
    case TaskPhase::kSuspended:
      return "suspended";
    case TaskPhase::kRecovering:
      return "recovering";
    case TaskPhase::kStopped:
      return "stopped";
    case TaskPhase::kWaiting:
      return "waiting";
  }
  return "unknown";
}

}  // namespace cellguard::control
