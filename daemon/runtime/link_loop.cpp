#include "daemon/runtime/link_loop.hpp"

#include <algorithm>
#include <span>

#include "daemon/rt/monotonic_clock.hpp"

namespace cellguard::runtime {
namespace {

orca::Endpoint endpoint(udp::Address a) noexcept { return {a.ip, a.port}; }
udp::Address address_of(orca::Endpoint e) noexcept { return {e.address, e.port}; }
std::int64_t to_us(std::int64_t ns) noexcept { return ns / 1000; }

}  // namespace

LinkLoop::LinkLoop(const orca::LinkConfig& config, udp::UdpSocket& socket, LinkLoopIo io)
    : link_(config), socket_(socket), io_(io), period_ns_(std::int64_t{config.period_us} * 1000) {}

void LinkLoop::send(labcomm::EncodeResult encoded) noexcept {
  if (!encoded.ok() ||
      socket_.send_to(std::span(tx_).first(encoded.size), address_of(link_.reply_to())).status !=
          udp::SendStatus::sent) {
    ++send_failures_;
  }
}

void LinkLoop::send_definitions(std::int64_t now_us) noexcept {
  send(codec_.write_version(tx_));
  for (std::size_t i = 0; i < orca::DaemonCodec::definition_count(); ++i) {
    send(codec_.write_sample_def(i, tx_));
  }
  link_.mark_definitions_sent(now_us);
}

void LinkLoop::answer_state(std::int64_t now_ns) noexcept {
  const orca::RobotState& state = link_.latest_state();
  // Answers to earlier cycles (run on the control thread's own deadline) are not answers to this state.
  (void)io_.command_ready.try_consume();
  io_.robot.publish(RobotSample{state, link_.session_id(), now_ns}, now_ns);
  io_.state_ready.post();

  if (link_.state() == orca::LinkState::monitoring) link_.start_commanding();
  bool answered = false;
  if (io_.command_ready.wait_until(now_ns + kAnswerWaitNs) == rt::WakeSignal::Wait::kSignalled) {
    handoff::Sample<CommandSample> answer;
    if (io_.command.try_read(answer) && answer.value.answers_seq == state.seq &&
        answer.value.session_id == link_.session_id()) {
      answered = true;
      if (!answer.value.hold) {
        target_.q = answer.value.q_ref;
        target_.qd = answer.value.qd_ref;
        has_target_ = true;
      }
    }
  }
  if (!answered) ++late_answers_;
  if (!has_target_) {
    // Nothing computed yet in this session: stand still where the robot is.
    target_.q = state.q;
    target_.qd = {};
  }
  const std::int64_t send_ns = rt::system_monotonic_clock().now_ns();
  const orca::CommandOutcome outcome = link_.make_command(target_, to_us(send_ns), command_);
  if (outcome != orca::CommandOutcome::no_state) send(codec_.write(command_, tx_));
  if (link_.definitions_due(to_us(send_ns))) send_definitions(to_us(send_ns));
}

void LinkLoop::tick(std::int64_t now_ns, bool fresh) noexcept {
  (void)link_.tick(to_us(now_ns));
  own_deadline_ns_ = fresh ? now_ns + period_ns_ + kDeadlineMarginNs : own_deadline_ns_ + period_ns_;
}

void LinkLoop::publish_status(std::int64_t now_ns) noexcept {
  LinkStatusSample status;
  status.state = link_.state();
  status.fault = link_.fault();
  status.session_id = link_.session_id();
  status.counters = link_.counters();
  status.quality = link_.quality();
  status.late_answers = late_answers_;
  io_.status.publish(status, now_ns);
}

bool LinkLoop::pass(std::int64_t now_ns) noexcept {
  const udp::RecvResult r = socket_.try_receive(rx_);
  bool received = false;
  if (r.status == udp::RecvStatus::datagram || r.status == udp::RecvStatus::truncated) {
    received = true;
    const std::size_t size = r.status == udp::RecvStatus::datagram ? r.size : 0;  // cut: malformed
    const std::int64_t now_us = to_us(now_ns);
    const orca::RxVerdict verdict =
        codec_.receive(std::span(rx_).first(size), endpoint(r.from), now_us, link_, reply_);
    switch (verdict) {
      case orca::RxVerdict::session_accepted:
        has_target_ = false;
        if (link_.definitions_due(now_us)) send_definitions(now_us);
        send(codec_.write(reply_, tx_));
        break;
      case orca::RxVerdict::session_rejected:
        send(codec_.write(reply_, tx_));
        break;
      case orca::RxVerdict::state_accepted: {
        const std::int64_t start_ns = now_ns;
        answer_state(now_ns);
        tick(now_ns, true);
        const std::int64_t done_ns = rt::system_monotonic_clock().now_ns();
        io_.stats.record_cycle(start_ns, 0, done_ns - start_ns);
        break;
      }
      default:
        break;
    }
  }
  if (own_deadline_ns_ != 0 && now_ns >= own_deadline_ns_) {
    tick(now_ns, false);
    io_.stats.add_missed_messages();
  }
  if ((++passes_ & 0xFF) == 0 || received) publish_status(now_ns);
  return received;
}

void LinkLoop::run(const std::atomic<bool>& stop) noexcept {
  rt::MonotonicClock& clock = rt::system_monotonic_clock();
  own_deadline_ns_ = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    const std::int64_t now = clock.now_ns();
    if (!pass(now)) {
      const std::int64_t wake =
          own_deadline_ns_ != 0 ? std::min(now + kPollNs, own_deadline_ns_) : now + kPollNs;
      clock.sleep_until_ns(wake);
    }
  }
  end_session(clock.now_ns());
  io_.stats.publish(clock.now_ns());
}

void LinkLoop::end_session(std::int64_t now_ns) noexcept {
  if (link_.state() == orca::LinkState::idle) return;
  link_.stop_commanding();
  orca::Session bye;
  bye.kind = static_cast<std::int32_t>(orca::SessionKind::bye);
  bye.session_id = link_.session_id();
  bye.protocol_version = orca::kProtocolVersion;
  bye.period_us = static_cast<std::int32_t>(period_ns_ / 1000);
  bye.n_joints = static_cast<std::int32_t>(orca::kJoints);
  (void)bye.text.assign("daemon shutting down");
  send(codec_.write(bye, tx_));
  publish_status(now_ns);
}

}  // namespace cellguard::runtime
