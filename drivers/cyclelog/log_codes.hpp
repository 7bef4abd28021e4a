#pragma once
// Names of the one-byte codes a cycle log stores (docs/log-format.md), for export, plots and messages.
// A code this build does not know reads as "code N" rather than failing: logs outlive builds.

#include <cstdint>
#include <string>

namespace cellguard::cyclelog {

std::string level_name(std::uint8_t code);        // control::DangerLevel: low, medium, high, stop
std::string override_name(std::uint8_t code);     // control::OverrideReason; "" for kNone
std::string phase_name(std::uint8_t code);        // control::TaskPhase
std::string spot_status_name(std::uint8_t code);  // sensing::SpotStatus
std::string event_kind_name(std::int32_t code);   // EventKind
std::string source_name(std::uint8_t code);       // LogSource: simulate, daemon
// control::PointFate: person (counted), cell (known obstacle), self (on the robot, or occluded by it),
// none (nothing in range), fault. An unknown code reads as "fault", not "code N": the export's fate
// columns keep to these five values, and a point of unknown fate was not counted.
std::string fate_name(std::uint8_t code);
// TruthHit: person:head, person:torso, person:arm, person:leg, robot, cell, none; "code N" when unknown.
std::string truth_name(std::uint8_t code);
// BodyPart: head, torso, arm, leg; "code N" when unknown.
std::string body_part_name(std::uint8_t code);

}  // namespace cellguard::cyclelog
