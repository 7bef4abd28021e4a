#include "drivers/cyclelog/log_codes.hpp"

#include "control/cycle.hpp"
#include "control/detection.hpp"
#include "drivers/cyclelog/log_samples.hpp"
#include "drivers/sensing/reading.hpp"

namespace cellguard::cyclelog {
namespace {

std::string unknown(long code) { return "code " + std::to_string(code); }

}  // namespace

// The control enums are named by control::to_string, so that logs, status and messages agree.
std::string level_name(std::uint8_t code) {
  if (code > static_cast<std::uint8_t>(control::DangerLevel::kWaiting)) return unknown(code);
  return control::to_string(static_cast<control::DangerLevel>(code));
}

std::string override_name(std::uint8_t code) {
  if (code == static_cast<std::uint8_t>(control::OverrideReason::kNone)) return "";
  if (code > static_cast<std::uint8_t>(control::OverrideReason::kSensingNotReady)) return unknown(code);
  return control::to_string(static_cast<control::OverrideReason>(code));
}

std::string phase_name(std::uint8_t code) {
  if (code > static_cast<std::uint8_t>(control::TaskPhase::kWaiting)) return unknown(code);
  return control::to_string(static_cast<control::TaskPhase>(code));
}

std::string spot_status_name(std::uint8_t code) {
  using sensing::SpotStatus;
  switch (static_cast<SpotStatus>(code)) {
    case SpotStatus::kValid:
      return "valid";
    case SpotStatus::kNothingInRange:
      return "nothing_in_range";
    case SpotStatus::kMinRange:
      return "min_range";
    case SpotStatus::kFault:
      return "fault";
  }
  return unknown(code);
}

std::string event_kind_name(std::int32_t code) {
  switch (static_cast<EventKind>(code)) {
    case EventKind::kSessionStart:
      return "session_start";
    case EventKind::kSessionEnd:
      return "session_end";
    case EventKind::kOverrideBegin:
      return "override_begin";
    case EventKind::kOverrideEnd:
      return "override_end";
    case EventKind::kReloadApplied:
      return "reload_applied";
    case EventKind::kReloadRejected:
      return "reload_rejected";
    case EventKind::kRecordsDropped:
      return "records_dropped";
    case EventKind::kNote:
      return "note";
  }
  return unknown(code);
}

// Occluded (the robot itself blocks the beam) reads as "self", like a reading of the robot: either way the
// robot explains what the spot sees. An unknown code is never "none".
std::string fate_name(std::uint8_t code) {
  using control::PointFate;
  switch (static_cast<PointFate>(code)) {
    case PointFate::kCounted:
      return "person";
    case PointFate::kKnownObstacle:
      return "cell";
    case PointFate::kSelf:
    case PointFate::kOccluded:
      return "self";
    case PointFate::kNoReading:
      return "none";
    case PointFate::kFault:
      break;
  }
  return "fault";
}

std::string truth_name(std::uint8_t code) {
  switch (static_cast<TruthHit>(code)) {
    case TruthHit::kNone:
      return "none";
    case TruthHit::kRobot:
      return "robot";
    case TruthHit::kCell:
      return "cell";
    case TruthHit::kPersonHead:
      return "person:head";
    case TruthHit::kPersonTorso:
      return "person:torso";
    case TruthHit::kPersonArm:
      return "person:arm";
    case TruthHit::kPersonLeg:
      return "person:leg";
  }
  return unknown(code);
}

std::string body_part_name(std::uint8_t code) {
  switch (static_cast<BodyPart>(code)) {
    case BodyPart::kHead:
      return "head";
    case BodyPart::kTorso:
      return "torso";
    case BodyPart::kArm:
      return "arm";
    case BodyPart::kLeg:
      return "leg";
  }
  return unknown(code);
}

std::string source_name(std::uint8_t code) {
  switch (static_cast<LogSource>(code)) {
    case LogSource::kSimulate:
      return "simulate";
    case LogSource::kDaemon:
      return "daemon";
  }
  return unknown(code);
}

}  // namespace cellguard::cyclelog
