#include "tools/sim_controller/egm_controller.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <string>

#include "drivers/orca/sequence.hpp"
#include "egm.pb.h"

namespace cellguard::sim {
namespace {

using orca::JointVector;

constexpr std::int64_t kSecondUs = 1'000'000;
constexpr std::size_t kMaxDrainPerWake = 64;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr double kRadPerDeg = std::numbers::pi / 180.0;

std::int64_t monotonic_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kSecondUs + ts.tv_nsec / 1000;
}

void check_probability(double p, const char* what) {
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument(std::string(what) + " must be in 0..1");
}

const ControllerConfig& validated(const ControllerConfig& c) {
  if (!(c.duration_s > 0.0) || c.duration_s > 24 * 3600.0) {
    throw std::invalid_argument("duration must be in (0, 86400] s");
  }
  if (c.period_us < 1000 || c.period_us > 100'000) throw std::invalid_argument("period must be 1..100 ms");
  if (c.daemon.port == 0) throw std::invalid_argument("the daemon's port must not be 0");
  const FaultPlan& f = c.faults;
  check_probability(f.loss, "loss");
  check_probability(f.duplicate, "duplicate");
  check_probability(f.reorder, "reorder");
  check_probability(f.corrupt, "corrupt");
  check_probability(f.truncate, "truncate");
  if (f.burst_length < 0) throw std::invalid_argument("burst length must be >= 0");
  if (!(f.delay_ms >= 0.0 && f.delay_ms <= 1000.0) || !(f.jitter_ms >= 0.0 && f.jitter_ms <= 1000.0)) {
    throw std::invalid_argument("delay and jitter must be in 0..1000 ms");
  }
  if (!(f.silence_s >= 0.0)) throw std::invalid_argument("silence duration must be >= 0");
  return c;
}

void set_degrees(abb::egm::EgmJoints& joints, const JointVector& rad) {
  for (std::size_t i = 0; i < orca::kJoints; ++i) joints.set_joints(static_cast<int>(i), rad[i] * kDegPerRad);
}

void fill_joints(abb::egm::EgmJoints& joints) {
  joints.mutable_joints()->Reserve(static_cast<int>(orca::kJoints));
  for (std::size_t i = 0; i < orca::kJoints; ++i) joints.add_joints(0.0);
}

}  // namespace

// Built once: each cycle only overwrites values, so neither sending nor receiving allocates (the reply's
// repeated fields keep their capacity across Clear()).
struct EgmController::Messages {
  abb::egm::EgmRobot robot;
  abb::egm::EgmSensor sensor;

  Messages() {
    robot.mutable_header()->set_mtype(abb::egm::EgmHeader::MSGTYPE_DATA);
    fill_joints(*robot.mutable_feedback()->mutable_joints());
    fill_joints(*robot.mutable_planned()->mutable_joints());
    robot.mutable_motorstate()->set_state(abb::egm::EgmMotorState::MOTORS_ON);
    robot.mutable_mcistate()->set_state(abb::egm::EgmMCIState::MCI_RUNNING);
    robot.mutable_rapidexecstate()->set_state(abb::egm::EgmRapidCtrlExecState::RAPID_RUNNING);
    robot.set_mciconvergencemet(false);
    robot.set_utilizationrate(0.0);
    sensor.mutable_header();
    fill_joints(*sensor.mutable_planned()->mutable_joints());
    fill_joints(*sensor.mutable_speedref()->mutable_joints());
  }
};

std::pair<std::size_t, std::size_t> EgmController::datagram_sizes() {
  Messages m;
  m.robot.mutable_header()->set_seqno(1);
  m.robot.mutable_header()->set_tm(1);
  m.sensor.mutable_header()->set_seqno(1);
  m.sensor.mutable_header()->set_tm(1);
  m.sensor.mutable_header()->set_mtype(abb::egm::EgmHeader::MSGTYPE_CORRECTION);
  return {m.robot.ByteSizeLong(), m.sensor.ByteSizeLong()};
}

EgmController::EgmController(const ControllerConfig& config)
    : config_(validated(config)),
      socket_(config.local),
      servo_(
          [&] {
            ServoParameters p = config.servo;
            p.period_s = config.period_us * 1e-6;
            return p;
          }(),
          config.q0),
      faults_rng_(config.seed),
      messages_(std::make_unique<Messages>()) {
  reference_ = config.q0;
}

EgmController::~EgmController() = default;

bool EgmController::chance(double p) {
  if (p <= 0.0) return false;
  return std::uniform_real_distribution<double>(0.0, 1.0)(faults_rng_) < p;
}

EgmControllerStats EgmController::run() {
  const std::int64_t period = config_.period_us;
  const std::int64_t start = monotonic_us();
  run_start_us_ = start;
  const std::int64_t end = start + static_cast<std::int64_t>(config_.duration_s * 1e6);
  std::int64_t next_tick = start;
  std::int64_t next_report = start + kSecondUs;
  start_session();
  while (!stop_requested_.load(std::memory_order_relaxed)) {
    std::int64_t now = monotonic_us();
    if (now >= end) break;
    drain(now);
    release_due(now);
    if (now >= next_tick) {
      stats_.max_tick_late_us = std::max(stats_.max_tick_late_us, now - next_tick);
      if (now - next_tick >= period) {
        // Woke a whole period late: count it and keep the phase rather than sending a burst.
        ++stats_.overruns;
        next_tick += (now - next_tick) / period * period;
      }
      tick(now, static_cast<double>(now - start) * 1e-6);
      next_tick += period;
      if (now >= next_report) {
        print_second(static_cast<double>(now - start) * 1e-6);
        next_report += kSecondUs;
      }
    }
    now = monotonic_us();
    // Woken by a reply as soon as it is queued (the round trip is timed to its arrival), else at the next
    // tick or delayed datagram, on absolute times: the period does not drift with the time spent computing.
    socket_.wait_readable_until(std::min({next_tick, pending_.next_release_us(), end}) * 1000);
  }
  stats_.rtt_mean_us = rtt_count_ > 0 ? rtt_sum_us_ / static_cast<double>(rtt_count_) : 0.0;
  return stats_;
}

void EgmController::start_session() {
  seqno_ = 0;
  stats_.seqno = 0;
  have_reply_ = false;
  first_reply_pending_ = true;
  awaiting_ = false;
  reference_ = servo_.q();  // a restarted EGM motion starts where the robot stands
  ++stats_.sessions;
}

bool EgmController::silent(double t_s) const noexcept {
  const FaultPlan& f = config_.faults;
  return f.silence_at_s >= 0 && t_s >= f.silence_at_s && t_s < f.silence_at_s + f.silence_s;
}

void EgmController::brake() noexcept {
  braked_ = true;
  stats_.motors_on = false;
  servo_.stop();
  reference_ = servo_.q();
  messages_->robot.mutable_motorstate()->set_state(abb::egm::EgmMotorState::MOTORS_OFF);
}

void EgmController::tick(std::int64_t now_us, double t_s) {
  ++stats_.cycles;
  const FaultPlan& f = config_.faults;
  if (!braked_ &&
      ((f.estop_at_s >= 0 && t_s >= f.estop_at_s) || (f.motors_off_at_s >= 0 && t_s >= f.motors_off_at_s))) {
    brake();
  }
  if (f.restart_at_s >= 0 && t_s >= f.restart_at_s && !restart_done_) {
    restart_done_ = true;
    start_session();
  }
  if (awaiting_ && !answered_) ++stats_.missed;
  awaiting_ = false;

  if (braked_) {
    servo_.stop();
  } else {
    servo_.step(reference_);
  }
  send_robot(now_us, t_s);
}

void EgmController::send_robot(std::int64_t now_us, double t_s) {
  abb::egm::EgmRobot& m = messages_->robot;
  abb::egm::EgmHeader& header = *m.mutable_header();
  header.set_seqno(seqno_);
  header.set_tm(static_cast<std::uint32_t>((now_us - run_start_us_) / 1000));
  set_degrees(*m.mutable_feedback()->mutable_joints(), servo_.q());
  set_degrees(*m.mutable_planned()->mutable_joints(), servo_.applied_reference());
  ++seqno_;  // wraps
  stats_.seqno = seqno_;

  const FaultPlan& f = config_.faults;
  if (silent(t_s)) {
    ++stats_.states_lost;
    return;
  }
  if (f.burst_at_s >= 0 && !burst_done_ && t_s >= f.burst_at_s) {
    burst_done_ = true;
    burst_left_ = f.burst_length;
  }
  if (burst_left_ > 0) {
    --burst_left_;
    ++stats_.states_lost;
    return;
  }
  if (chance(f.loss)) {
    ++stats_.states_lost;
    return;
  }
  std::size_t size = m.ByteSizeLong();
  if (size > tx_buffer_.size()) return;
  m.SerializeWithCachedSizesToArray(tx_buffer_.data());
  if (chance(f.corrupt)) {
    const auto at = std::uniform_int_distribution<std::size_t>(0, size - 1)(faults_rng_);
    tx_buffer_[at] ^= static_cast<std::uint8_t>(std::uniform_int_distribution<int>(1, 255)(faults_rng_));
    ++stats_.corrupted;
  } else if (size > 1 && chance(f.truncate)) {
    size = std::uniform_int_distribution<std::size_t>(1, size - 1)(faults_rng_);
    ++stats_.truncated;
  }
  std::int64_t extra_us = 0;
  if (chance(f.reorder)) {
    extra_us = config_.period_us + config_.period_us / 4;  // goes out after the next EgmRobot
    ++stats_.reordered;
  }
  const int copies = chance(f.duplicate) ? 2 : 1;
  if (copies == 2) ++stats_.duplicated;
  // The round trip starts when the EgmRobot leaves, not when this tick began (see SimulatedController).
  sent_us_ = monotonic_us();
  for (int i = 0; i < copies; ++i) transmit(std::span(tx_buffer_).first(size), now_us, extra_us);
  ++stats_.states_sent;
  awaiting_ = true;
  answered_ = false;
  sent_q_ = servo_.q();
}

void EgmController::transmit(std::span<const std::uint8_t> bytes, std::int64_t now_us,
                             std::int64_t extra_delay_us) {
  const FaultPlan& f = config_.faults;
  double delay_us = f.delay_ms * 1000.0 + static_cast<double>(extra_delay_us);
  if (f.jitter_ms > 0)
    delay_us += std::uniform_real_distribution<double>(0.0, f.jitter_ms * 1000.0)(faults_rng_);
  if (delay_us >= 1.0) {
    if (pending_.push(bytes, now_us + static_cast<std::int64_t>(delay_us))) {
      ++stats_.delayed;
    } else {
      ++stats_.states_lost;  // the delay line is full: like a router dropping from a full queue
    }
    return;
  }
  if (socket_.send_to(bytes, config_.daemon).status != udp::SendStatus::sent) ++stats_.send_errors;
}

void EgmController::release_due(std::int64_t now_us) {
  pending_.release_due(now_us, [this](std::span<const std::uint8_t> bytes) {
    if (socket_.send_to(bytes, config_.daemon).status != udp::SendStatus::sent) ++stats_.send_errors;
  });
}

void EgmController::drain(std::int64_t now_us) {
  for (std::size_t i = 0; i < kMaxDrainPerWake; ++i) {
    const udp::RecvResult r = socket_.try_receive(rx_buffer_);
    if (r.status == udp::RecvStatus::no_data) return;
    if (r.status == udp::RecvStatus::error) continue;  // e.g. ECONNREFUSED before the daemon listens
    if (r.from != config_.daemon) {
      ++stats_.wrong_source;
      continue;
    }
    if (r.status == udp::RecvStatus::truncated) {
      ++stats_.malformed;
      continue;
    }
    handle_sensor(std::span(rx_buffer_).first(r.size), now_us);
  }
}

void EgmController::handle_sensor(std::span<const std::uint8_t> bytes, std::int64_t now_us) {
  abb::egm::EgmSensor& s = messages_->sensor;
  s.Clear();
  if (!s.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())) || !s.has_header() ||
      !s.header().has_seqno() || !s.has_planned() ||
      s.planned().joints().joints_size() != static_cast<int>(orca::kJoints)) {
    ++stats_.malformed;
    return;
  }
  JointVector q{};
  for (std::size_t i = 0; i < orca::kJoints; ++i) {
    q[i] = s.planned().joints().joints(static_cast<int>(i)) * kRadPerDeg;
    if (!std::isfinite(q[i])) {
      ++stats_.malformed;
      return;
    }
  }
  const std::uint32_t seqno = s.header().seqno();
  if (have_reply_ &&
      !orca::seq_newer(static_cast<std::int32_t>(seqno), static_cast<std::int32_t>(last_reply_seqno_))) {
    ++stats_.stale;
    return;
  }
  ++stats_.commands;
  if (awaiting_ && !answered_) {
    answered_ = true;
    ++stats_.commands_on_time;
    const std::int64_t rtt = now_us - sent_us_;
    if (rtt_count_ == 0 || rtt < stats_.rtt_min_us) stats_.rtt_min_us = rtt;
    stats_.rtt_max_us = std::max(stats_.rtt_max_us, rtt);
    second_rtt_max_us_ = std::max(second_rtt_max_us_, rtt);
    rtt_sum_us_ += static_cast<double>(rtt);
    ++rtt_count_;
    std::vector<std::int64_t>* samples = config_.rtt_samples;
    if (samples != nullptr && samples->size() < samples->capacity()) samples->push_back(rtt);
    if (first_reply_pending_) {
      first_reply_pending_ = false;
      for (std::size_t i = 0; i < orca::kJoints; ++i) {
        stats_.first_reply_step_deg =
            std::max(stats_.first_reply_step_deg, std::abs(q[i] - sent_q_[i]) * kDegPerRad);
      }
    }
  } else {
    ++stats_.late;
  }
  // The sensor must never ask for a step beyond the robot's speed limits (a small margin for rounding
  // and the degree conversion).
  if (have_reply_) {
    for (std::size_t i = 0; i < orca::kJoints; ++i) {
      const double allowed = config_.servo.max_speed[i] * config_.period_us * 1e-6;
      if (std::abs(q[i] - last_reply_q_[i]) > allowed * (1 + 1e-9) + 1e-9) {
        ++stats_.speed_violations;
        break;
      }
    }
  }
  have_reply_ = true;
  last_reply_seqno_ = seqno;
  last_reply_q_ = q;
  if (!braked_) reference_ = q;  // brakes on: references have no effect
}

void EgmController::print_second(double t_s) {
  if (config_.report != nullptr) {
    const EgmControllerStats& a = second_start_;
    const EgmControllerStats& b = stats_;
    const std::uint64_t rtt_n = rtt_count_ - second_rtt_count_;
    const double rtt_mean = rtt_n > 0 ? (rtt_sum_us_ - second_rtt_sum_us_) / static_cast<double>(rtt_n) : 0.0;
    const auto n = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
    char line[400];
    std::snprintf(
        line, sizeof line,
        "t=%6.1f s  egm seqno %10u motors %-3s  robots %3llu lost %llu dup %llu reord %llu corrupt %llu "
        "trunc %llu  replies %3llu on time %3llu late %llu missed %llu stale %llu  "
        "rtt mean/max %.2f/%.2f ms  overruns %llu\n",
        t_s, static_cast<unsigned>(seqno_), braked_ ? "off" : "on", n(b.states_sent - a.states_sent),
        n(b.states_lost - a.states_lost), n(b.duplicated - a.duplicated), n(b.reordered - a.reordered),
        n(b.corrupted - a.corrupted), n(b.truncated - a.truncated), n(b.commands - a.commands),
        n(b.commands_on_time - a.commands_on_time), n(b.late - a.late), n(b.missed - a.missed),
        n(b.stale - a.stale), rtt_mean * 1e-3, static_cast<double>(second_rtt_max_us_) * 1e-3,
        n(b.overruns - a.overruns));
    *config_.report << line << std::flush;
  }
  second_start_ = stats_;
  second_rtt_count_ = rtt_count_;
  second_rtt_sum_us_ = rtt_sum_us_;
  second_rtt_max_us_ = 0;
}

}  // namespace cellguard::sim
