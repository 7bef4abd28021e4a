#pragma once

#include <cstdint>

// What both simulated controllers count over a run, in the link's terms: a state is an ORCA robot_state
// or an EgmRobot, a command a joint_command or the EgmSensor answering it. Each controller's own totals
// (sim::ControllerStats, sim::EgmControllerStats) add what only its protocol has.
namespace cellguard::sim {

struct ControllerTotals {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;         // ticks that woke more than one period late (host overload)
  std::int64_t max_tick_late_us = 0;  // the latest a tick ran after its deadline
  std::uint64_t sessions = 0;
  std::uint64_t states_sent = 0;  // handed to the network (duplicates count once)
  std::uint64_t states_lost = 0;  // dropped by loss, bursts or silence
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t truncated = 0;
  std::uint64_t delayed = 0;           // datagrams that went through the delay line
  std::uint64_t commands = 0;          // valid commands of the session
  std::uint64_t commands_on_time = 0;  // the first answer to the latest state, before the next tick
  std::uint64_t late = 0;              // answers after the next tick (EGM: or further ones to the same state)
  std::uint64_t missed = 0;            // periods without an answer
  std::uint64_t wrong_source = 0;
  std::uint64_t malformed = 0;
  std::uint64_t send_errors = 0;       // sendto failed (e.g. no daemon listening yet)
  std::uint64_t speed_violations = 0;  // command steps beyond the speed limits
  std::int64_t rtt_min_us = 0;         // state sent -> the command answering it received
  std::int64_t rtt_max_us = 0;
  double rtt_mean_us = 0.0;
};

}  // namespace cellguard::sim
