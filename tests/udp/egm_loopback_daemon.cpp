#include "tests/udp/egm_loopback_daemon.hpp"

#include <time.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <span>

#include "tools/sim_controller/servo_model.hpp"

namespace cellguard::test {
namespace {

constexpr std::int64_t kPollUs = 200;
constexpr std::int64_t kDeadlineMarginUs = 2000;

void sleep_until_us(std::int64_t t_us) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_us / 1'000'000);
  ts.tv_nsec = static_cast<long>((t_us % 1'000'000) * 1000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

egm::EgmConfig loopback_egm_config(std::uint16_t robot_port) {
  egm::EgmConfig c;
  c.robot_address = udp::kLoopback;
  c.robot_port = robot_port;
  c.max_joint_speed = sim::irb140_speed_limits();
  return c;
}

EgmLoopbackDaemon::EgmLoopbackDaemon() : socket_(udp::Address{udp::kLoopback, 0}) {}

void EgmLoopbackDaemon::run(const egm::EgmConfig& config, double duration_s, const TargetFunction& target) {
  egm::EgmSession session(config);
  session.request_commanding(true);
  std::array<std::uint8_t, 4096> rx{};
  std::array<std::uint8_t, 1024> tx{};
  record_.changes.reserve(64);
  record_.commanding_starts.reserve(16);

  const std::int64_t period = config.period_us;
  const std::int64_t start = monotonic_us();
  const std::int64_t end = start + static_cast<std::int64_t>(duration_s * 1e6);
  std::int64_t own_deadline = start + period + kDeadlineMarginUs;
  orca::LinkState last_state = session.state();
  std::int64_t previous_pass = start;

  auto do_tick = [&](std::int64_t now, bool fresh_state) {
    const orca::TickResult t = session.tick(now);
    ++record_.ticks;
    if (t.action == orca::TickAction::controlled_stop) {
      ++record_.stop_ticks;
      if (record_.first_stop_us == 0) {
        record_.first_stop_us = now;
        record_.state_before_stop_us = record_.last_state_us;
      }
    }
    own_deadline = fresh_state ? now + period + kDeadlineMarginUs : own_deadline + period;
  };

  for (;;) {
    // After stop(), what already arrived is still taken: the controller's last EgmRobot is not lost to
    // the race between its send and the stop.
    const bool stopping = stop_.load(std::memory_order_relaxed);
    const udp::RecvResult r = socket_.try_receive(rx);
    if (stopping && r.status != udp::RecvStatus::datagram && r.status != udp::RecvStatus::truncated) break;
    const std::int64_t now = monotonic_us();
    if (now >= end) break;
    record_.max_loop_gap_us = std::max(record_.max_loop_gap_us, now - previous_pass);
    previous_pass = now;
    if (r.status == udp::RecvStatus::datagram || r.status == udp::RecvStatus::truncated) {
      const std::size_t size = r.status == udp::RecvStatus::datagram ? r.size : rx.size() + 1;
      // A cut datagram is handed on at its full length only as "too large": never read past the buffer.
      const std::span<const std::uint8_t> bytes =
          size <= rx.size() ? std::span<const std::uint8_t>(rx).first(size) : std::span<const std::uint8_t>();
      const egm::EgmRxVerdict v = session.on_datagram({r.from.ip, r.from.port}, bytes, now);
      if (v == egm::EgmRxVerdict::accepted || v == egm::EgmRxVerdict::session_started) {
        record_.last_state_us = now;
        const orca::RobotState& state = session.latest().robot;
        const egm::EgmReply reply =
            session.make_reply(target(static_cast<double>(now - start) * 1e-6, state), now, tx);
        const orca::JointCommand& command = session.last_command();
        if (reply.outcome == orca::CommandOutcome::bumpless) {
          record_.commanding_starts.push_back({static_cast<std::int32_t>(session.counters().sessions),
                                               reply.outcome, command.q_ref, state.q});
        }
        if (reply.outcome == orca::CommandOutcome::hold) {
          ++record_.hold_replies;
          if (command.q_ref == state.q) ++record_.hold_replies_measured;
        }
        if (session.latest().motor != egm::MotorState::on) ++record_.replies_while_motors_off;
        if (reply.size > 0) {
          const udp::Address to{session.reply_to().address, session.reply_to().port};
          if (socket_.send_to(std::span(tx).first(reply.size), to).status != udp::SendStatus::sent) {
            ++record_.sends_failed;
          }
        }
        record_.state_at_last_reply = session.state();
        do_tick(now, true);
      }
    }
    if (now >= own_deadline) do_tick(now, false);
    if (session.state() != last_state) {
      last_state = session.state();
      record_.changes.push_back(
          {now, last_state, session.fault(), static_cast<std::int32_t>(session.counters().sessions)});
    }
    if (r.status == udp::RecvStatus::no_data) sleep_until_us(std::min(now + kPollUs, own_deadline));
  }
  counters_ = session.counters();
  final_state_ = session.state();
}

}  // namespace cellguard::test
