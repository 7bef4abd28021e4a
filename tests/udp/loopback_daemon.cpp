#include "tests/udp/loopback_daemon.hpp"

#include <time.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <span>

#include "tools/sim_controller/servo_model.hpp"

namespace cellguard::test {
namespace {

// With nothing queued the loop sleeps this long (absolute clock_nanosleep), so its own deadline is met
// to this granularity. Not SO_RCVTIMEO: Linux rounds that to whole jiffies (4 ms at HZ=250).
constexpr std::int64_t kPollUs = 200;
// Without a state, the cycle runs on its own: first at the period plus this margin after the last fresh
// state (so scheduling jitter of the controller is not a miss), then every period.
constexpr std::int64_t kDeadlineMarginUs = 2000;

orca::Endpoint endpoint(udp::Address a) { return {a.ip, a.port}; }
udp::Address address_of(orca::Endpoint e) { return {e.address, e.port}; }

void sleep_until_us(std::int64_t t_us) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_us / 1'000'000);
  ts.tv_nsec = static_cast<long>((t_us % 1'000'000) * 1000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

std::int64_t monotonic_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

orca::LinkConfig loopback_link_config(std::uint16_t controller_port) {
  orca::LinkConfig c;
  c.controller_address = udp::kLoopback;
  c.controller_port = controller_port;
  c.max_joint_speed = sim::irb140_speed_limits();
  return c;
}

LoopbackDaemon::LoopbackDaemon() : socket_(udp::Address{udp::kLoopback, 0}) {}

void LoopbackDaemon::run(const orca::LinkConfig& config, double duration_s, const TargetFunction& target) {
  orca::SessionRules link(config);
  orca::DaemonCodec codec;
  std::array<std::uint8_t, 2048> rx{};
  std::array<std::uint8_t, orca::DaemonCodec::kMaxDatagram + 64> tx{};
  record_.changes.reserve(64);
  record_.commanding_starts.reserve(16);

  const std::int64_t period = config.period_us;
  const std::int64_t start = monotonic_us();
  const std::int64_t end = start + static_cast<std::int64_t>(duration_s * 1e6);
  std::int64_t own_deadline = start + period + kDeadlineMarginUs;
  orca::LinkState last_state = link.state();
  orca::Session reply;
  orca::JointCommand command;
  std::int64_t previous_pass = start;

  auto send = [&](labcomm::EncodeResult r) {
    if (!r.ok() || socket_.send_to(std::span(tx).first(r.size), address_of(link.reply_to())).status !=
                       udp::SendStatus::sent) {
      ++record_.sends_failed;
    }
  };
  auto send_definitions = [&](std::int64_t now) {
    send(codec.write_version(tx));
    for (std::size_t i = 0; i < orca::DaemonCodec::definition_count(); ++i)
      send(codec.write_sample_def(i, tx));
    link.mark_definitions_sent(now);
  };
  auto do_tick = [&](std::int64_t now, bool fresh_state) {
    const orca::TickResult t = link.tick(now);
    ++record_.ticks;
    if (t.action == orca::TickAction::fresh) ++record_.fresh_ticks;
    if (t.action == orca::TickAction::hold) ++record_.hold_ticks;
    if (t.action == orca::TickAction::controlled_stop) {
      ++record_.stop_ticks;
      if (record_.first_stop_us == 0) {
        record_.first_stop_us = now;
        record_.state_before_stop_us = record_.last_state_us;
      }
    }
    own_deadline = fresh_state ? now + period + kDeadlineMarginUs : own_deadline + period;
  };

  while (!stop_.load(std::memory_order_relaxed)) {
    const udp::RecvResult r = socket_.try_receive(rx);
    const std::int64_t now = monotonic_us();
    if (now >= end) break;
    record_.max_loop_gap_us = std::max(record_.max_loop_gap_us, now - previous_pass);
    previous_pass = now;
    if (r.status == udp::RecvStatus::datagram || r.status == udp::RecvStatus::truncated) {
      const std::size_t size = r.status == udp::RecvStatus::datagram ? r.size : 0;  // cut: malformed
      const orca::RxVerdict v = codec.receive(std::span(rx).first(size), endpoint(r.from), now, link, reply);
      switch (v) {
        case orca::RxVerdict::session_accepted:
          // Definitions first, so the controller can decode the accept.
          if (link.definitions_due(now)) send_definitions(now);
          send(codec.write(reply, tx));
          break;
        case orca::RxVerdict::session_rejected:
          send(codec.write(reply, tx));
          break;
        case orca::RxVerdict::state_accepted: {
          record_.last_state_us = now;
          if (link.state() == orca::LinkState::monitoring) link.start_commanding();
          const orca::CommandOutcome outcome = link.make_command(
              target(static_cast<double>(now - start) * 1e-6, link.latest_state()), now, command);
          if (outcome == orca::CommandOutcome::bumpless) {
            record_.commanding_starts.push_back(
                {link.session_id(), outcome, command.q_ref, link.latest_state().q});
          }
          if (outcome != orca::CommandOutcome::no_state) send(codec.write(command, tx));
          if (link.definitions_due(now)) send_definitions(now);
          do_tick(now, true);
          break;
        }
        default:
          break;
      }
    }
    if (now >= own_deadline) do_tick(now, false);
    if (link.state() != last_state) {
      last_state = link.state();
      record_.changes.push_back({now, last_state, link.fault(), link.session_id()});
    }
    if (r.status == udp::RecvStatus::no_data) sleep_until_us(std::min(now + kPollUs, own_deadline));
  }
  counters_ = link.counters();
  final_state_ = link.state();
}

}  // namespace cellguard::test
