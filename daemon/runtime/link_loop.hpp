#pragma once

// The link thread's loop body (docs/protocol.md), for the ORCA-style interface and for ABB EGM alike:
// receives the controller's datagrams through the protocol's LinkWire, runs the one set of link rules
// (orca::SessionRules), hands each fresh robot state to the control thread
// and sends the command that answers it as soon as the control thread has computed it. When the answer is
// late or says hold, the link brakes from its last reference; too many late answers in a row are a
// controlled stop with the fault "control answers late".
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>

#include "daemon/handoff/latest_value.hpp"
#include "daemon/rt/monotonic_clock.hpp"
#include "daemon/rt/thread_stats.hpp"
#include "daemon/rt/wake_signal.hpp"
#include "daemon/runtime/handoff_types.hpp"
#include "daemon/runtime/link_wire.hpp"
#include "drivers/orca/session_rules.hpp"
#include "drivers/udp/udp_socket.hpp"

namespace cellguard::runtime {

struct LinkLoopIo {
  handoff::LatestValue<RobotSample>& robot;        // out: fresh states
  rt::WakeSignal& state_ready;                     // out: posted with every fresh state
  handoff::LatestValue<CommandSample>& command;    // in: the control thread's answer
  rt::WakeSignal& command_ready;                   // in: posted with every answer
  handoff::LatestValue<LinkStatusSample>& status;  // out: for the supervisor
  rt::ThreadStatsRecorder& stats;
  // in: advanced by the supervisor for every `cellguard reset`; answered in LinkStatusSample::rearm_*.
  const std::atomic<std::uint32_t>& rearm_requests;
};

struct LinkLoopConfig {
  orca::LinkConfig link;
  WireConfig wire;                       // the protocol (orca or egm) and its own settings
  orca::JointVector max_acceleration{};  // rad/s^2 per joint: how hard the link may brake; every entry > 0
  int max_late_answers = 3;              // late answers in a row while commanding: controlled stop
};

class LinkLoop {
 public:
  // The kernel's receive buffer (SO_RCVBUF request; Linux doubles it): after a stall at most about 100
  // states are queued (a state takes about 1.3 KiB of it). While a session pins its peer the socket is
  // connected to it, so datagrams of any other source never take room in it (a flood from another port).
  static constexpr int kReceiveBufferBytes = 64 * 1024;
  // At most this many datagrams per pass, more than the buffer holds (about 160 small ones): one pass
  // reaches the newest state of a backlog, and a flood cannot keep the loop from its own deadline.
  static constexpr int kMaxDatagramsPerPass = 256;
  // Without a session the loop still wakes this often to see the stop request.
  static constexpr std::int64_t kIdleWaitNs = 10'000'000;
  // Without a state, the link ticks on its own deadline: the period plus this margin after the last one.
  static constexpr std::int64_t kDeadlineMarginNs = 2'000'000;

  // Throws std::invalid_argument on a bad configuration, udp::UdpError if the socket cannot be set up.
  // `clock` (the daemon's one real-time clock, shared with the control and sensor loops) times the pass,
  // the commands and the shutdown; it must outlive the loop. The waits themselves (ppoll on the socket,
  // the answer's semaphore) are absolute CLOCK_MONOTONIC deadlines.
  LinkLoop(const LinkLoopConfig& config, udp::UdpSocket& socket, LinkLoopIo io, rt::MonotonicClock& clock);

  // Until `stop` is set; then leaves commanding, answers the next state with a hold and says bye.
  void run(const std::atomic<bool>& stop) noexcept;

  // One pass: the queued datagrams (at most kMaxDatagramsPerPass; only the newest state is answered),
  // a reset request, then the own deadline. Returns false when nothing was received.
  bool pass(std::int64_t now_ns) noexcept;
  // When the loop must run again if no datagram comes (absolute CLOCK_MONOTONIC ns).
  [[nodiscard]] std::int64_t next_deadline_ns(std::int64_t now_ns) const noexcept;

  // Sends a bye (if the protocol has one) and leaves commanding (shutdown).
  void end_session(std::int64_t now_ns) noexcept;

  const orca::SessionRules& link() const noexcept { return link_; }
  WireProtocol protocol() const noexcept { return protocol_; }
  std::uint64_t late_answers() const noexcept { return late_answers_; }
  std::uint64_t send_failures() const noexcept { return send_failures_; }
  // connect() or disconnect() refused by the kernel (retried at the next pass; the link still drops
  // strangers itself).
  std::uint64_t peer_filter_failures() const noexcept { return peer_filter_failures_; }
  // The stages of the states answered on time so far (also in every published LinkStatusSample).
  const StatePathTiming& path_timing() const noexcept { return path_; }
  // From any thread (tests count the passes of a running loop).
  std::uint64_t passes() const noexcept { return passes_.load(std::memory_order_relaxed); }

 private:
  void send(std::size_t size, orca::Endpoint to) noexcept;  // the first `size` bytes of tx_
  void send(std::span<const std::uint8_t> bytes, orca::Endpoint to) noexcept;
  void send_definitions(std::int64_t now_us) noexcept;
  void receive_one(const udp::RecvResult& r, std::int64_t now_ns, bool& fresh) noexcept;
  void answer_state(std::int64_t now_ns) noexcept;
  // Waits for the control thread's answer to `state`; true when it came in time.
  bool take_answer(const orca::RobotState& state, std::int64_t now_ns) noexcept;
  void record_path(std::int64_t woke_ns, std::int64_t handed_ns, std::int64_t sent_ns) noexcept;
  void tick(std::int64_t now_ns, bool fresh) noexcept;
  void serve_rearm(std::int64_t now_ns) noexcept;
  void follow_peer() noexcept;
  void publish_status(std::int64_t now_ns) noexcept;

  std::unique_ptr<LinkWire> wire_;
  orca::SessionRules& link_;  // the wire's
  WireProtocol protocol_;
  udp::UdpSocket& socket_;
  LinkLoopIo io_;
  rt::MonotonicClock& clock_;
  orca::JointVector max_acceleration_;
  int max_late_answers_;
  std::array<std::uint8_t, 2048> rx_{};
  std::array<std::uint8_t, kMaxWireDatagram> tx_{};
  std::array<std::uint8_t, kMaxWireDatagram> reply_tx_{};  // an answer to a hello, sent after the definitions
  orca::JointCommand command_{};                           // the last command sent: where braking starts
  bool has_reference_ = false;                             // command_ belongs to this session
  bool last_substituted_ = false;  // the last command sent was the link's own brake, not the answer
  orca::JointTarget target_{};
  std::int64_t period_ns_;
  double period_s_;
  std::int64_t own_deadline_ns_ = 0;
  bool stopping_ = false;  // shutdown: never start commanding again, do not wait for answers
  bool answered_since_stop_ = false;
  int late_in_a_row_ = 0;
  std::uint64_t late_answers_ = 0;
  std::uint64_t held_answers_ = 0;
  std::uint64_t send_failures_ = 0;
  std::uint64_t peer_filter_failures_ = 0;
  std::atomic<std::uint64_t> passes_{0};  // written by the loop's thread only
  // The answer taken last: when the control thread woke for it, published it, and this thread woke.
  std::int64_t answer_control_woke_ns_ = 0;
  std::int64_t answer_published_ns_ = 0;
  std::int64_t answer_woke_ns_ = 0;
  StatePathTiming path_;
  std::uint32_t rearm_answered_ = 0;
  orca::RearmOutcome rearm_outcome_ = orca::RearmOutcome::not_in_fault;
};

}  // namespace cellguard::runtime
