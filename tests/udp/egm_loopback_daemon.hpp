#pragma once

// A minimal EGM daemon side for the loopback tests: UdpSocket + EgmSession (with its EgmCodec) in one
// loop. Each accepted EgmRobot is answered at once with an EgmSensor (commanding is always requested) and
// ticks the session; without EgmRobot the loop ticks at its own deadline. It records what the tests
// check: state changes, ticks, the first reply of each commanding phase, and the hold replies.

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "drivers/egm/session.hpp"
#include "drivers/udp/udp_socket.hpp"
#include "tests/udp/loopback_daemon.hpp"

namespace cellguard::test {

struct EgmDaemonRecord {
  std::vector<StateChange> changes;                // session_id: the session count at the change
  std::vector<CommandingStart> commanding_starts;  // session_id: the session count
  std::int64_t last_state_us = 0;
  std::int64_t first_stop_us = 0;
  std::int64_t state_before_stop_us = 0;
  orca::LinkState state_at_last_reply = orca::LinkState::idle;
  std::uint64_t ticks = 0;
  std::uint64_t stop_ticks = 0;
  std::uint64_t hold_replies = 0;           // replies holding the measured position ...
  std::uint64_t hold_replies_measured = 0;  // ... that equal the measured position exactly
  std::uint64_t replies_while_motors_off = 0;
  std::uint64_t sends_failed = 0;
  std::int64_t max_loop_gap_us = 0;  // the longest between two passes of the loop (it sleeps <= 0.2 ms)
};

class EgmLoopbackDaemon {
 public:
  EgmLoopbackDaemon();  // binds 127.0.0.1 on an ephemeral port

  [[nodiscard]] udp::Address address() const noexcept { return socket_.local_address(); }

  void run(const egm::EgmConfig& config, double duration_s, const TargetFunction& target);
  void stop() noexcept { stop_.store(true); }

  // After run() returned.
  [[nodiscard]] const EgmDaemonRecord& record() const noexcept { return record_; }
  [[nodiscard]] const egm::EgmCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] orca::LinkState final_state() const noexcept { return final_state_; }

 private:
  udp::UdpSocket socket_;
  std::atomic<bool> stop_{false};
  EgmDaemonRecord record_;
  egm::EgmCounters counters_;
  orca::LinkState final_state_ = orca::LinkState::idle;
};

// EgmConfig for a robot on 127.0.0.1 (any port unless given) with the IRB 140 limits.
[[nodiscard]] egm::EgmConfig loopback_egm_config(std::uint16_t robot_port = 0);

}  // namespace cellguard::test
