#pragma once

// The simulated IRC5 for the ABB EGM link (docs/protocol.md, "ABB EGM" and "Simulated controller"). It is
// the UDP client: every period (absolute CLOCK_MONOTONIC deadlines) it sends an EgmRobot to the daemon
// (header seqno from 0 for each session, tm in ms since the run started, feedBack and planned joints in
// degrees, motors ON, MCI RUNNING, RAPID RUNNING), applies the planned joints of each EgmSensor to the
// servo model and reports link statistics once per second. It reuses ControllerConfig; of its FaultPlan
// it applies loss, loss bursts, duplicates, corruption, truncation, silence, restart (seqno back to 0,
// the robot standing where it is), emergency stop and motors off (both: motors OFF, brakes), and delay,
// jitter and reordering of the EgmRobot datagrams through the same delay line as the ORCA mode. The
// protobuf messages are built once, so a cycle does not allocate. One thread: run() returns after the
// configured duration or after stop().

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <utility>

#include "drivers/orca/samples.hpp"
#include "drivers/udp/udp_socket.hpp"
#include "tools/sim_controller/delay_line.hpp"
#include "tools/sim_controller/servo_model.hpp"
#include "tools/sim_controller/simulated_controller.hpp"

namespace cellguard::sim {

inline constexpr std::uint16_t kDefaultEgmDaemonPort = 6511;

// Controller-side totals over the whole run: the common ones (a state is an EgmRobot, a command an
// EgmSensor with 6 finite planned joints), and EGM's own.
struct EgmControllerStats : ControllerTotals {
  std::uint64_t stale = 0;  // reply seqno not newer than the last applied one
  // The first reply of each session against the feedBack of the EgmRobot it answered: the largest joint
  // difference, degrees (bumpless: ~0).
  double first_reply_step_deg = 0.0;
  std::uint32_t seqno = 0;  // of the next EgmRobot
  bool motors_on = true;
};

class EgmController {
 public:
  // Binds the socket (throws udp::UdpError) and validates the configuration (std::invalid_argument).
  explicit EgmController(const ControllerConfig& config);
  // The encoded sizes of one EgmRobot of this controller and of an EgmSensor with planned joints and
  // speedRef (what the daemon answers with): a transport baseline sends datagrams of these sizes.
  static std::pair<std::size_t, std::size_t> datagram_sizes();
  ~EgmController();
  EgmController(const EgmController&) = delete;
  EgmController& operator=(const EgmController&) = delete;

  [[nodiscard]] udp::Address local_address() const noexcept { return socket_.local_address(); }

  // Runs until the duration is over or stop() is called. Returns the totals.
  EgmControllerStats run();
  // From any thread.
  void stop() noexcept { stop_requested_.store(true, std::memory_order_relaxed); }

  // Safe only from the thread that runs run(), or after it returned.
  [[nodiscard]] const EgmControllerStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const ServoModel& servo() const noexcept { return servo_; }

 private:
  struct Messages;  // the protobuf messages, kept across cycles

  void tick(std::int64_t now_us, double t_s);
  void start_session();
  void brake() noexcept;
  [[nodiscard]] bool silent(double t_s) const noexcept;
  void send_robot(std::int64_t now_us, double t_s);
  void drain(std::int64_t now_us);
  void handle_sensor(std::span<const std::uint8_t> bytes, std::int64_t now_us);
  // Sends now or queues for later (delay, jitter, reordering).
  void transmit(std::span<const std::uint8_t> bytes, std::int64_t now_us, std::int64_t extra_delay_us);
  void release_due(std::int64_t now_us);
  void print_second(double t_s);
  bool chance(double p);

  ControllerConfig config_;
  udp::UdpSocket socket_;
  ServoModel servo_;
  std::mt19937_64 faults_rng_;
  std::atomic<bool> stop_requested_{false};
  std::unique_ptr<Messages> messages_;

  std::int64_t run_start_us_ = 0;
  std::uint32_t seqno_ = 0;
  bool braked_ = false;
  bool restart_done_ = false;
  bool burst_done_ = false;
  int burst_left_ = 0;
  orca::JointVector reference_{};  // latest planned joints, rad
  bool have_reply_ = false;        // a reply was applied in this session
  bool first_reply_pending_ = true;
  std::uint32_t last_reply_seqno_ = 0;
  orca::JointVector last_reply_q_{};
  bool awaiting_ = false;  // the EgmRobot sent last tick awaits its reply
  bool answered_ = false;  // ... and has one
  std::int64_t sent_us_ = 0;
  orca::JointVector sent_q_{};

  static constexpr std::size_t kTxBytes = 1024;
  static constexpr std::size_t kPendingSlots = 64;
  DelayLine<kPendingSlots, kTxBytes> pending_;
  std::array<std::uint8_t, kTxBytes> tx_buffer_{};
  std::array<std::uint8_t, 2048> rx_buffer_{};

  EgmControllerStats stats_;
  EgmControllerStats second_start_;
  double rtt_sum_us_ = 0.0;
  std::uint64_t rtt_count_ = 0;
  double second_rtt_sum_us_ = 0.0;
  std::uint64_t second_rtt_count_ = 0;
  std::int64_t second_rtt_max_us_ = 0;
};

}  // namespace cellguard::sim
