#pragma once

// The link thread's loop body for the ORCA-style interface (docs/protocol.md): receives the controller's
// datagrams, runs the session rules (orca::OrcaLink), hands each fresh robot state to the control thread
// and sends the command that answers it as soon as the control thread has computed it.
#include <array>
#include <atomic>
#include <cstdint>

#include "daemon/handoff/latest_value.hpp"
#include "daemon/rt/thread_stats.hpp"
#include "daemon/rt/wake_signal.hpp"
#include "daemon/runtime/handoff_types.hpp"
#include "drivers/orca/daemon_codec.hpp"
#include "drivers/orca/link.hpp"
#include "drivers/udp/udp_socket.hpp"

namespace cellguard::runtime {

struct LinkLoopIo {
  handoff::LatestValue<RobotSample>& robot;        // out: fresh states
  rt::WakeSignal& state_ready;                     // out: posted with every fresh state
  handoff::LatestValue<CommandSample>& command;    // in: the control thread's answer
  rt::WakeSignal& command_ready;                   // in: posted with every answer
  handoff::LatestValue<LinkStatusSample>& status;  // out: for the supervisor
  rt::ThreadStatsRecorder& stats;
};

class LinkLoop {
 public:
  // How long a state waits for its answer before the link answers with a hold itself. The controller
  // expects the answer within its period; the control step takes tens of microseconds.
  static constexpr std::int64_t kAnswerWaitNs = 1'500'000;
  // With nothing queued the loop sleeps this long (absolute clock_nanosleep): its own deadline is met to
  // this granularity. Not SO_RCVTIMEO, which Linux rounds to whole jiffies.
  static constexpr std::int64_t kPollNs = 200'000;
  // Without a state, the link ticks on its own deadline: the period plus this margin after the last one.
  static constexpr std::int64_t kDeadlineMarginNs = 2'000'000;

  LinkLoop(const orca::LinkConfig& config, udp::UdpSocket& socket, LinkLoopIo io);

  // Until `stop` is set; then ends the session cleanly (hold, bye).
  void run(const std::atomic<bool>& stop) noexcept;

  // One pass: at most one datagram, then the own deadline. Returns false when nothing was received.
  bool pass(std::int64_t now_ns) noexcept;

  // Sends a bye and leaves commanding (shutdown).
  void end_session(std::int64_t now_ns) noexcept;

  const orca::OrcaLink& link() const noexcept { return link_; }
  std::uint64_t late_answers() const noexcept { return late_answers_; }
  std::uint64_t send_failures() const noexcept { return send_failures_; }

 private:
  void send(labcomm::EncodeResult encoded) noexcept;
  void send_definitions(std::int64_t now_us) noexcept;
  void answer_state(std::int64_t now_ns) noexcept;
  void tick(std::int64_t now_ns, bool fresh) noexcept;
  void publish_status(std::int64_t now_ns) noexcept;

  orca::OrcaLink link_;
  orca::DaemonCodec codec_;
  udp::UdpSocket& socket_;
  LinkLoopIo io_;
  std::array<std::uint8_t, 2048> rx_{};
  std::array<std::uint8_t, orca::DaemonCodec::kMaxDatagram + 64> tx_{};
  orca::Session reply_{};
  orca::JointCommand command_{};
  orca::JointTarget target_{};  // the last answer of the control thread (held when it is late)
  bool has_target_ = false;
  std::int64_t period_ns_;
  std::int64_t own_deadline_ns_ = 0;
  std::uint64_t late_answers_ = 0;
  std::uint64_t send_failures_ = 0;
  std::uint64_t passes_ = 0;
};

}  // namespace cellguard::runtime
