#pragma once

// A minimal daemon side for the loopback tests: the link thread and the control thread of the real
// daemon folded into one loop. It receives datagrams with cellguard_udp, runs DaemonCodec + SessionRules,
// answers each fresh state at once with a command and ticks once per cycle (after the answer, or at its
// own deadline when no state came). It records what the tests check: link state changes, ticks, the
// first command of each commanding phase.

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "drivers/orca/daemon_codec.hpp"
#include "drivers/orca/session_rules.hpp"
#include "drivers/udp/udp_socket.hpp"

namespace cellguard::test {

[[nodiscard]] std::int64_t monotonic_us() noexcept;

struct StateChange {
  std::int64_t t_us = 0;
  orca::LinkState state = orca::LinkState::idle;
  orca::LinkFault fault = orca::LinkFault::none;
  std::int32_t session_id = 0;
};

struct CommandingStart {
  std::int32_t session_id = 0;
  orca::CommandOutcome outcome = orca::CommandOutcome::no_state;
  orca::JointVector commanded{};
  orca::JointVector measured{};
};

struct DaemonRecord {
  std::vector<StateChange> changes;
  std::vector<CommandingStart> commanding_starts;
  std::int64_t last_state_us = 0;         // last accepted state
  std::int64_t first_stop_us = 0;         // first controlled_stop tick (0: none)
  std::int64_t state_before_stop_us = 0;  // last accepted state before that stop
  std::uint64_t ticks = 0;
  std::uint64_t fresh_ticks = 0;
  std::uint64_t hold_ticks = 0;
  std::uint64_t stop_ticks = 0;
  std::uint64_t sends_failed = 0;
  std::int64_t max_loop_gap_us = 0;  // the longest between two passes of the loop (it sleeps <= 0.2 ms)
};

// The target of the control step: time since the daemon started, the latest state -> joint target.
using TargetFunction = std::function<orca::JointTarget(double t_s, const orca::RobotState& state)>;

class LoopbackDaemon {
 public:
  LoopbackDaemon();  // binds 127.0.0.1 on an ephemeral port

  [[nodiscard]] udp::Address address() const noexcept { return socket_.local_address(); }

  // Runs for `duration_s` (or until stop()); commands (start_commanding) whenever the link allows.
  void run(const orca::LinkConfig& config, double duration_s, const TargetFunction& target);
  void stop() noexcept { stop_.store(true); }

  // After run() returned.
  [[nodiscard]] const DaemonRecord& record() const noexcept { return record_; }
  [[nodiscard]] const orca::LinkCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] orca::LinkState final_state() const noexcept { return final_state_; }

 private:
  udp::UdpSocket socket_;
  std::atomic<bool> stop_{false};
  DaemonRecord record_;
  orca::LinkCounters counters_;
  orca::LinkState final_state_ = orca::LinkState::idle;
};

// LinkConfig for a controller on 127.0.0.1 (any port unless given) with the IRB 140 limits.
[[nodiscard]] orca::LinkConfig loopback_link_config(std::uint16_t controller_port = 0);

}  // namespace cellguard::test
