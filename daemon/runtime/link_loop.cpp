#include "daemon/runtime/link_loop.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

#include "daemon/rt/monotonic_clock.hpp"
#include "drivers/orca/speed_limit.hpp"

namespace cellguard::runtime {
namespace {

orca::Endpoint endpoint(udp::Address a) noexcept { return {a.ip, a.port}; }
udp::Address address_of(orca::Endpoint e) noexcept { return {e.address, e.port}; }
std::int64_t to_us(std::int64_t ns) noexcept { return ns / 1000; }

const LinkLoopConfig& checked(const LinkLoopConfig& config) {
  for (const double a : config.max_acceleration) {
    if (!std::isfinite(a) || a <= 0.0) {
      throw std::invalid_argument("link loop: max_acceleration must be finite and positive for every joint");
    }
  }
  if (config.max_late_answers < 1) throw std::invalid_argument("link loop: max_late_answers must be >= 1");
  return config;
}

}  // namespace

LinkLoop::LinkLoop(const LinkLoopConfig& config, udp::UdpSocket& socket, LinkLoopIo io,
                   rt::MonotonicClock& clock)
    : wire_(make_link_wire(checked(config).wire, config.link)),
      link_(wire_->link()),
      protocol_(config.wire.protocol),
      socket_(socket),
      io_(io),
      clock_(clock),
      max_acceleration_(config.max_acceleration),
      max_late_answers_(config.max_late_answers),
      period_ns_(std::int64_t{config.link.period_us} * 1000),
      period_s_(static_cast<double>(config.link.period_us) * 1e-6) {
  socket_.set_receive_buffer(kReceiveBufferBytes);
}

void LinkLoop::send(std::size_t size, orca::Endpoint to) noexcept { send(std::span(tx_).first(size), to); }

void LinkLoop::send(std::span<const std::uint8_t> bytes, orca::Endpoint to) noexcept {
  if (bytes.empty() || socket_.send_to(bytes, address_of(to)).status != udp::SendStatus::sent)
    ++send_failures_;
}

void LinkLoop::send_definitions(std::int64_t now_us) noexcept {
  for (std::size_t i = 0; i < wire_->definition_count(); ++i)
    send(wire_->write_definition(i, tx_), link_.peer());
  link_.mark_definitions_sent(now_us);
}

bool LinkLoop::take_answer(const orca::RobotState& state, std::int64_t now_ns) noexcept {
  bool answered = false;
  bool hold = true;
  if (io_.command_ready.wait_until(now_ns + kAnswerDeadlineNs) == rt::WakeSignal::Wait::kSignalled) {
    answer_woke_ns_ = clock_.now_ns();
    handoff::Sample<CommandSample> answer;
    if (io_.command.try_read(answer) && answer.value.answers_seq == state.seq &&
        answer.value.session_id == link_.session_id()) {
      answered = true;
      hold = answer.value.hold;
      answer_control_woke_ns_ = answer.value.woke_ns;
      answer_published_ns_ = answer.timestamp_ns;
      if (!hold) {
        target_.q = answer.value.q_ref;
        target_.qd = answer.value.qd_ref;
      }
    }
  }
  if (answered) {
    late_in_a_row_ = 0;
  } else {
    ++late_answers_;
    ++late_in_a_row_;
  }
  if (answered && hold) ++held_answers_;
  if (late_in_a_row_ >= max_late_answers_ && link_.state() == orca::LinkState::commanding) {
    link_.fault_stop(orca::LinkFault::answers_late);
  }
  // A late or held answer, and every answer after a controlled stop, brakes from the last reference: a
  // stale target would keep the robot moving, a jump to the measured position would be a step.
  last_substituted_ = hold || link_.state() == orca::LinkState::fault;
  if (last_substituted_) {
    if (has_reference_) {
      orca::brake_step(command_.q_ref, command_.qd_ref, max_acceleration_, period_s_, target_.q, target_.qd);
    } else {
      target_.q = state.q;
      target_.qd = {};
    }
  }
  return answered;
}

void LinkLoop::answer_state(std::int64_t now_ns) noexcept {
  const orca::RobotState& state = link_.latest_state();
  // Answers to earlier cycles (run on the control thread's own deadline) are not answers to this state.
  (void)io_.command_ready.try_consume();
  RobotSample sample{state, link_.session_id(), now_ns, link_.counters().rearms};
  sample.sent_substituted = has_reference_ && last_substituted_;
  sample.sent_q_ref = command_.q_ref;
  sample.sent_qd_ref = command_.qd_ref;
  const std::int64_t handed_ns = clock_.now_ns();
  io_.robot.publish(sample, now_ns);
  io_.state_ready.post();

  bool answered = false;
  if (!stopping_) {
    if (link_.state() == orca::LinkState::monitoring) link_.start_commanding();
    answered = take_answer(state, now_ns);
  }
  const std::int64_t send_ns = clock_.now_ns();
  const orca::CommandOutcome outcome = link_.make_command(target_, to_us(send_ns), command_);
  if (outcome != orca::CommandOutcome::no_state) {
    send(wire_->write_command(command_, tx_), link_.peer());
    has_reference_ = true;
    if (stopping_) answered_since_stop_ = true;
    if (answered) record_path(now_ns, handed_ns, clock_.now_ns());
  }
  if (link_.definitions_due(to_us(send_ns))) send_definitions(to_us(send_ns));
}

// The stages of one state answered in time (a hold too: the answer came). The control thread's two
// timestamps are on the same CLOCK_MONOTONIC and each follows the other thread's mark it waited for, so the
// stages partition the total; only a wait that returned for an earlier post could end before the answer was
// published, and then the link's own stage starts at the publication.
void LinkLoop::record_path(std::int64_t woke_ns, std::int64_t handed_ns, std::int64_t sent_ns) noexcept {
  const std::int64_t link_again_ns = std::max(answer_woke_ns_, answer_published_ns_);
  path_.receive.record(handed_ns - woke_ns);
  path_.to_control.record(answer_control_woke_ns_ - handed_ns);
  path_.step.record(answer_published_ns_ - answer_control_woke_ns_);
  path_.to_link.record(link_again_ns - answer_published_ns_);
  path_.send.record(sent_ns - link_again_ns);
  path_.total.record(sent_ns - woke_ns);
}

void LinkLoop::tick(std::int64_t now_ns, bool fresh) noexcept {
  (void)link_.tick(to_us(now_ns));
  own_deadline_ns_ = fresh ? now_ns + period_ns_ + kDeadlineMarginNs : own_deadline_ns_ + period_ns_;
  // The comm timeout is decided at its configured time, not at the first own deadline after it.
  if (const std::int64_t due_us = link_.timeout_due_us(); due_us != 0) {
    own_deadline_ns_ = std::min(own_deadline_ns_, due_us * 1000);
  }
}

void LinkLoop::serve_rearm(std::int64_t now_ns) noexcept {
  const std::uint32_t request = io_.rearm_requests.load(std::memory_order_acquire);
  if (request == rearm_answered_) return;
  rearm_answered_ = request;
  if (link_.fault() == orca::LinkFault::answers_late && late_in_a_row_ > 0) {
    rearm_outcome_ = orca::RearmOutcome::answers_late;
  } else {
    rearm_outcome_ = link_.rearm(to_us(now_ns));
  }
  publish_status(now_ns);
}

// The kernel filters for the link rules: while they pin the session's peer the socket is connected to it,
// and without (no session, or it timed out) anyone may say hello again.
void LinkLoop::follow_peer() noexcept {
  const bool pin = link_.peer_pinned();
  const udp::Address peer = address_of(link_.peer());
  if (pin == socket_.connected() && (!pin || socket_.peer() == peer)) return;
  if ((pin ? socket_.connect(peer) : socket_.disconnect()) != 0) ++peer_filter_failures_;
}

void LinkLoop::publish_status(std::int64_t now_ns) noexcept {
  LinkStatusSample status;
  status.state = link_.state();
  status.fault = link_.fault();
  status.session_id = link_.session_id();
  status.counters = link_.counters();
  status.quality = link_.quality();
  status.late_answers = late_answers_;
  status.held_answers = held_answers_;
  status.send_failures = send_failures_;
  status.peer_filter_failures = peer_filter_failures_;
  status.rearm_answered = rearm_answered_;
  status.rearm_outcome = rearm_outcome_;
  status.path = path_;
  io_.status.publish(status, now_ns);
}

void LinkLoop::receive_one(const udp::RecvResult& r, std::int64_t now_ns, bool& fresh) noexcept {
  const std::size_t size = r.status == udp::RecvStatus::datagram ? r.size : 0;  // cut: malformed
  const std::int64_t now_us = to_us(now_ns);
  const WireReceipt receipt = wire_->receive(std::span(rx_).first(size), endpoint(r.from), now_us, reply_tx_);
  if (receipt.session_started) {
    // A new session: braking starts from its own first reference, and states of an earlier one are void.
    has_reference_ = false;
    late_in_a_row_ = 0;
    fresh = false;
    own_deadline_ns_ = now_ns + period_ns_ + kDeadlineMarginNs;
  }
  // The definitions go before the accept: the controller must know the samples before it sends states.
  if (receipt.verdict == orca::RxVerdict::session_accepted && link_.definitions_due(now_us)) {
    send_definitions(now_us);
  }
  if (receipt.reply_size > 0) send(std::span(reply_tx_).first(receipt.reply_size), link_.reply_to());
  if (receipt.verdict == orca::RxVerdict::session_ended) fresh = false;
  if (receipt.verdict == orca::RxVerdict::state_accepted) fresh = true;
}

bool LinkLoop::pass(std::int64_t now_ns) noexcept {
  const std::uint64_t passes = passes_.load(std::memory_order_relaxed) + 1;
  passes_.store(passes, std::memory_order_relaxed);
  bool received = false;
  bool fresh = false;
  // Drain to the newest state: after a stall only the latest state is answered, not each queued one.
  for (int i = 0; i < kMaxDatagramsPerPass; ++i) {
    const udp::RecvResult r = socket_.try_receive(rx_);
    if (r.status == udp::RecvStatus::no_data) break;
    if (r.status == udp::RecvStatus::error) continue;  // e.g. a reported ICMP error: read once, gone
    received = true;
    receive_one(r, now_ns, fresh);
    follow_peer();  // at once: the rest of the pass (the wait for the answer) is filtered already
  }
  serve_rearm(now_ns);
  follow_peer();
  bool ticked = false;
  if (fresh) {
    answer_state(now_ns);
    tick(now_ns, true);
    ticked = true;
    io_.stats.record_cycle(now_ns, 0, clock_.now_ns() - now_ns);
  } else if (own_deadline_ns_ != 0 && now_ns >= own_deadline_ns_) {
    tick(now_ns, false);
    ticked = true;
    io_.stats.add_missed_messages();
  }
  follow_peer();  // a comm timeout frees the socket for a new hello
  if (received || ticked || (passes & 0xFF) == 0) publish_status(now_ns);
  return received;
}

std::int64_t LinkLoop::next_deadline_ns(std::int64_t now_ns) const noexcept {
  const std::int64_t idle = now_ns + kIdleWaitNs;
  return own_deadline_ns_ != 0 ? std::min(idle, own_deadline_ns_) : idle;
}

void LinkLoop::run(const std::atomic<bool>& stop) noexcept {
  own_deadline_ns_ = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    (void)pass(clock_.now_ns());
    (void)socket_.wait_readable_until(next_deadline_ns(clock_.now_ns()));
  }
  // The controller's last command is a hold: the next state is answered with one before the bye.
  stopping_ = true;
  link_.stop_commanding();
  const std::int64_t give_up_ns = clock_.now_ns() + period_ns_ + kDeadlineMarginNs;
  while (link_.state() != orca::LinkState::idle && !answered_since_stop_ && clock_.now_ns() < give_up_ns) {
    if (socket_.wait_readable_until(give_up_ns)) (void)pass(clock_.now_ns());
  }
  end_session(clock_.now_ns());
  io_.stats.publish(clock_.now_ns());
}

void LinkLoop::end_session(std::int64_t now_ns) noexcept {
  if (link_.state() == orca::LinkState::idle) return;
  link_.stop_commanding();
  if (const std::size_t size = wire_->write_bye(tx_); size > 0) send(size, link_.peer());
  publish_status(now_ns);
}

}  // namespace cellguard::runtime
