#pragma once

// Configuration of the daemon side of the ORCA-style link. Set-up only: the link copies it.

#include <cstdint>
#include <string_view>

#include "drivers/orca/samples.hpp"

namespace cellguard::orca {

// A datagram's source or destination: IPv4 address and UDP port, both in host byte order.
struct Endpoint {
  std::uint32_t address = 0;
  std::uint16_t port = 0;
  friend constexpr bool operator==(const Endpoint&, const Endpoint&) = default;
};

// Link quality grades (docs/protocol.md, "Link quality"). A grade needs every condition of its row.
struct QualityThresholds {
  double excellent_success = 0.99;  // fraction of the last 100 cycles with a fresh state
  double good_success = 0.95;
  double fair_success = 0.80;
  std::int64_t excellent_rtt_max_us = 5000;  // command sent -> first state that acknowledges it
  std::int64_t good_rtt_max_us = 7000;
  int excellent_late = 0;  // cycles in the window where the controller counted a late command
  int good_late = 2;
  // The ORCA controller acknowledges each command, so its round trip is measured and a grade above fair
  // needs it. EGM acknowledges nothing: there the grade rests on fresh states and lateness alone.
  bool needs_round_trip = true;
};

struct LinkConfig {
  std::uint32_t controller_address = 0;  // only datagrams from here are read
  std::uint16_t controller_port = 0;     // 0: any source port (the controller may pick an ephemeral one)
  std::int32_t protocol_version = kProtocolVersion;
  std::int32_t period_us = kDefaultPeriodUs;
  int timeout_periods = 5;   // missing state this long: controlled stop, fault "comm timeout"
  int max_bad_in_a_row = 3;  // malformed / wrong-session / non-finite datagrams in a row: fault
  // A state's seq may run ahead of the periods elapsed since the latest state by this many (bunching,
  // reordering); one further ahead is dropped, so that one forged datagram cannot make all later ones stale.
  int seq_jump_margin = 10;
  JointVector max_joint_speed{};  // rad/s per joint, the robot's limits; every entry > 0
  QualityThresholds quality;
};

// Empty when the configuration is usable, otherwise what is wrong with it.
[[nodiscard]] std::string_view validate(const LinkConfig& config) noexcept;

}  // namespace cellguard::orca
