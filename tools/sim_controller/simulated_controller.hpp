#pragma once

// The simulated IRC5 for the ORCA-style link (docs/protocol.md, controller side). It owns the 250 Hz
// clock (absolute CLOCK_MONOTONIC deadlines), starts a session with a new random session_id and a hello,
// sends VERSION and its SAMPLE_DEFs at session start and once per second, sends robot_state every period,
// applies each joint_command to a servo model and reports link statistics once per second. Seeded fault
// injection acts on what it sends (see FaultPlan). One thread: run() returns after the configured duration
// or after stop().

#include <array>
#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <random>
#include <vector>

#include "drivers/labcomm/labcomm.hpp"
#include "drivers/orca/samples.hpp"
#include "drivers/udp/udp_socket.hpp"
#include "tools/sim_controller/controller_totals.hpp"
#include "tools/sim_controller/delay_line.hpp"
#include "tools/sim_controller/servo_model.hpp"

namespace cellguard::sim {

inline constexpr std::uint16_t kDefaultDaemonPort = 6510;

// Faults, all on the controller -> daemon direction (what the daemon must survive). Times are seconds
// since run() started; a negative time means "never". Probabilities apply per robot_state datagram.
struct FaultPlan {
  double loss = 0.0;       // each state lost with this probability
  double burst_at_s = -1;  // from here, `burst_length` consecutive states are lost
  int burst_length = 0;
  double delay_ms = 0.0;     // every datagram leaves this much later ...
  double jitter_ms = 0.0;    // ... plus a uniform 0..jitter (so datagrams may overtake each other)
  double duplicate = 0.0;    // a state is sent twice
  double reorder = 0.0;      // a state is held back until after the next one
  double corrupt = 0.0;      // one random byte of a state is flipped
  double truncate = 0.0;     // a state loses 1..n-1 bytes at its end
  double silence_at_s = -1;  // nothing at all is sent for `silence_s`
  double silence_s = 0.0;
  double restart_at_s = -1;     // a new session (new id, hello, definitions, fresh decoder)
  double estop_at_s = -1;       // emergency stop: motors off, brakes, status bit 2
  double motors_off_at_s = -1;  // motors off: brakes, status bit 0 cleared
};

// A command of the session as it arrived (CLOCK_MONOTONIC us).
struct ReceivedCommand {
  std::int64_t received_us = 0;
  orca::JointCommand command;
};

struct ControllerConfig {
  udp::Address local{udp::kLoopback, 0};  // port 0: an ephemeral port
  udp::Address daemon{udp::kLoopback, kDefaultDaemonPort};
  double duration_s = 10.0;
  std::uint64_t seed = 1;  // fault injection; session ids are fresh random numbers every run
  std::int32_t period_us = orca::kDefaultPeriodUs;
  orca::JointVector q0{0.0, -0.3, 0.4, 0.0, 0.5, 0.0};  // rad, where the robot starts
  ServoParameters servo;
  FaultPlan faults;
  std::ostream* report = nullptr;  // per-second statistics; nullptr: silent
  // Every round trip in us, in order, while the vector's reserved capacity lasts (it never grows here):
  // for percentiles. nullptr: only the min, mean and max of ControllerStats.
  std::vector<std::int64_t>* rtt_samples = nullptr;
  // Every valid command of the session, in order, on the same terms: what the daemon sent when.
  std::vector<ReceivedCommand>* command_samples = nullptr;
};

// Controller-side totals over the whole run: the common ones, and the ORCA session's own.
struct ControllerStats : ControllerTotals {
  std::uint64_t hellos_sent = 0;
  std::uint64_t accepts = 0;
  std::uint64_t rejects = 0;
  std::uint64_t definitions_sent = 0;  // VERSION + SAMPLE_DEF datagrams
  std::uint64_t wrong_session = 0;
  std::int32_t session_id = 0;  // the current one
  std::int32_t status = 0;
};

class SimulatedController {
 public:
  // Binds the socket (throws udp::UdpError) and validates the configuration (std::invalid_argument).
  explicit SimulatedController(const ControllerConfig& config);

  [[nodiscard]] udp::Address local_address() const noexcept { return socket_.local_address(); }

  // Runs until the duration is over or stop() is called. Returns the totals.
  ControllerStats run();
  // From any thread.
  void stop() noexcept { stop_requested_.store(true, std::memory_order_relaxed); }
  // From any thread: the largest joint speed (rad/s) of the last valid command.
  [[nodiscard]] double commanded_speed() const noexcept {
    return commanded_speed_.load(std::memory_order_relaxed);
  }

  // Totals so far; safe only from the thread that runs run(), or after it returned.
  [[nodiscard]] const ControllerStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const ServoModel& servo() const noexcept { return servo_; }

 private:
  static constexpr std::size_t kPendingSlots = 64;
  static constexpr std::size_t kSentRing = 64;

  void tick(std::int64_t now_us, double t_s);
  void start_session(std::int64_t now_us);
  void send_definitions(std::int64_t now_us);
  void send_hello(std::int64_t now_us);
  void send_state(std::int64_t now_us);
  void brake(orca::StatusBit cause) noexcept;
  [[nodiscard]] bool silent(std::int64_t now_us) const noexcept;
  void drain(std::int64_t now_us);
  void handle_datagram(std::span<const std::uint8_t> bytes, std::int64_t now_us);
  void handle_command(const orca::JointCommand& command, std::int64_t now_us);
  void handle_session(const orca::Session& message);
  // Sends now or queues for later (delay, jitter, reordering). No fault applied here.
  void transmit(std::span<const std::uint8_t> bytes, std::int64_t now_us, std::int64_t extra_delay_us);
  void release_due(std::int64_t now_us);
  [[nodiscard]] std::int64_t next_release_us() const noexcept;
  void print_second(double t_s);
  bool chance(double p);

  ControllerConfig config_;
  udp::UdpSocket socket_;
  ServoModel servo_;
  std::mt19937_64 faults_rng_;
  std::mt19937_64 session_rng_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<double> commanded_speed_{0.0};

  labcomm::Encoder encoder_;
  labcomm::OutgoingSample<orca::RobotState> tx_state_;
  labcomm::OutgoingSample<orca::Session> tx_session_;
  labcomm::Decoder decoder_;
  labcomm::IncomingSample<orca::JointCommand> rx_command_;
  labcomm::IncomingSample<orca::Session> rx_session_;
  orca::JointCommand command_scratch_;
  orca::Session session_scratch_;

  // Session.
  std::int32_t session_id_ = 0;
  bool accepted_ = false;
  std::int32_t seq_ = 0;        // of the next state
  std::int32_t first_seq_ = 0;  // first state of the session
  std::int64_t last_hello_us_ = 0;
  std::int64_t last_definitions_us_ = 0;
  std::int32_t status_ = 0;
  bool braked_ = false;
  orca::JointVector reference_{};  // latest commanded position
  bool have_command_ = false;
  orca::JointVector last_command_q_{};
  std::int32_t last_command_seq_ = 0;
  std::int32_t latest_answered_ = 0;  // newest state seq a command answered
  bool awaiting_ = false;             // the state sent last tick expects its answer before this one
  bool awaiting_owed_ = false;        // ... and was sent after the accept, so a missing answer is a miss
  std::int32_t awaiting_seq_ = 0;
  std::int32_t session_late_ = 0;
  std::int32_t session_missed_ = 0;
  std::int64_t run_start_us_ = 0;
  bool in_hold_ = true;
  std::array<std::int64_t, kSentRing> sent_us_{};
  std::array<std::int32_t, kSentRing> sent_seq_{};
  int burst_left_ = 0;
  bool burst_done_ = false;
  bool restart_done_ = false;

  DelayLine<kPendingSlots, 512> pending_;
  std::array<std::uint8_t, 512> scratch_{};
  std::array<std::uint8_t, 2048> rx_buffer_{};

  ControllerStats stats_;
  ControllerStats second_start_;  // totals at the start of the current second, for the report
  double rtt_sum_us_ = 0.0;
  std::uint64_t rtt_count_ = 0;
  std::int64_t second_rtt_max_us_ = 0;
  std::uint64_t second_rtt_count_ = 0;
  double second_rtt_sum_us_ = 0.0;
};

}  // namespace cellguard::sim
