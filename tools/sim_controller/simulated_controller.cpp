#include "tools/sim_controller/simulated_controller.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <stdexcept>

#include "drivers/orca/sequence.hpp"

namespace cellguard::sim {
namespace {

using orca::JointVector;
using orca::status_mask;
using orca::StatusBit;

constexpr std::int64_t kSecondUs = 1'000'000;
constexpr std::int64_t kHelloRetryUs = 100'000;
constexpr std::size_t kMaxDrainPerWake = 64;

static_assert(labcomm::max_packet_size<orca::RobotState>() <= 512);
static_assert(labcomm::max_packet_size<orca::Session>() <= 512);

std::int64_t monotonic_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kSecondUs + ts.tv_nsec / 1000;
}

bool all_finite(const JointVector& v) noexcept {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

void check_probability(double p, const char* what) {
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument(std::string(what) + " must be in 0..1");
}

void validate(const ControllerConfig& c) {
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
}

}  // namespace

SimulatedController::SimulatedController(const ControllerConfig& config)
    : config_((validate(config), config)),
      socket_(config.local),
      servo_(
          [&] {
            ServoParameters p = config.servo;
            p.period_s = config.period_us * 1e-6;
            return p;
          }(),
          config.q0),
      faults_rng_(config.seed),
      session_rng_(std::random_device{}() ^ static_cast<std::uint64_t>(monotonic_us())),
      tx_state_(encoder_.add<orca::RobotState>()),
      tx_session_(encoder_.add<orca::Session>()),
      rx_command_(decoder_.add<orca::JointCommand>()),
      rx_session_(decoder_.add<orca::Session>()) {
  reference_ = config.q0;
  status_ = status_mask(StatusBit::motors_on);
}

bool SimulatedController::chance(double p) {
  if (p <= 0.0) return false;
  return std::uniform_real_distribution<double>(0.0, 1.0)(faults_rng_) < p;
}

ControllerStats SimulatedController::run() {
  const std::int64_t period = config_.period_us;
  const std::int64_t start = monotonic_us();
  run_start_us_ = start;
  const std::int64_t end = start + static_cast<std::int64_t>(config_.duration_s * 1e6);
  std::int64_t next_tick = start;
  std::int64_t next_report = start + kSecondUs;
  start_session(start);
  while (!stop_requested_.load(std::memory_order_relaxed)) {
    std::int64_t now = monotonic_us();
    if (now >= end) break;
    drain(now);
    release_due(now);
    if (now >= next_tick) {
      stats_.max_tick_late_us = std::max(stats_.max_tick_late_us, now - next_tick);
      if (now - next_tick >= period) {
        // Woke a whole period late: count it and keep the phase rather than sending a burst of states.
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
    // Woken by a command as soon as it is queued, so that the round trip is timed to the arrival.
    const std::int64_t wake = std::min({next_tick, next_release_us(), end});
    socket_.wait_readable_until(wake * 1000);
  }
  // Tell the daemon the session is over (a best effort: it may be lost like any datagram).
  if (session_id_ != 0) {
    orca::Session bye;
    bye.kind = static_cast<std::int32_t>(orca::SessionKind::bye);
    bye.session_id = session_id_;
    bye.protocol_version = orca::kProtocolVersion;
    bye.period_us = config_.period_us;
    bye.n_joints = static_cast<std::int32_t>(orca::kJoints);
    const labcomm::EncodeResult r = encoder_.write(tx_session_, bye, scratch_);
    if (r.ok()) socket_.send_to(std::span(scratch_).first(r.size), config_.daemon);
  }
  stats_.rtt_mean_us = rtt_count_ > 0 ? rtt_sum_us_ / static_cast<double>(rtt_count_) : 0.0;
  return stats_;
}

void SimulatedController::start_session(std::int64_t now_us) {
  std::int32_t id = 0;
  while (id == 0 || id == session_id_) {
    id = static_cast<std::int32_t>(session_rng_() & 0x7FFFFFFF);
  }
  session_id_ = id;
  stats_.session_id = id;
  accepted_ = false;
  seq_ = static_cast<std::int32_t>(session_rng_() & 0xFFFF);
  first_seq_ = seq_;
  decoder_.reset();  // a restarted controller has forgotten the daemon's definitions
  have_command_ = false;
  awaiting_ = false;
  in_hold_ = true;
  session_late_ = 0;
  session_missed_ = 0;
  sent_seq_.fill(0);
  sent_us_.fill(0);
  ++stats_.sessions;
  send_definitions(now_us);
  send_hello(now_us);
}

bool SimulatedController::silent(std::int64_t now_us) const noexcept {
  const FaultPlan& f = config_.faults;
  if (f.silence_at_s < 0) return false;
  const double t = static_cast<double>(now_us - run_start_us_) * 1e-6;
  return t >= f.silence_at_s && t < f.silence_at_s + f.silence_s;
}

void SimulatedController::send_definitions(std::int64_t now_us) {
  last_definitions_us_ = now_us;
  if (silent(now_us)) return;
  labcomm::EncodeResult r = encoder_.write_version(scratch_);
  if (r.ok()) transmit(std::span(scratch_).first(r.size), now_us, 0);
  for (std::size_t i = 0; i < encoder_.sample_count(); ++i) {
    r = encoder_.write_sample_def(i, scratch_);
    if (r.ok()) transmit(std::span(scratch_).first(r.size), now_us, 0);
  }
  stats_.definitions_sent += 1 + encoder_.sample_count();
}

void SimulatedController::send_hello(std::int64_t now_us) {
  last_hello_us_ = now_us;
  if (silent(now_us)) return;
  orca::Session hello;
  hello.kind = static_cast<std::int32_t>(orca::SessionKind::hello);
  hello.session_id = session_id_;
  hello.protocol_version = orca::kProtocolVersion;
  hello.period_us = config_.period_us;
  hello.n_joints = static_cast<std::int32_t>(orca::kJoints);
  const labcomm::EncodeResult r = encoder_.write(tx_session_, hello, scratch_);
  if (r.ok()) transmit(std::span(scratch_).first(r.size), now_us, 0);
  ++stats_.hellos_sent;
}

void SimulatedController::brake(StatusBit cause) noexcept {
  braked_ = true;
  status_ &= ~status_mask(StatusBit::motors_on);
  if (cause == StatusBit::emergency_stop) status_ |= status_mask(StatusBit::emergency_stop);
  servo_.stop();
  reference_ = servo_.q();
}

void SimulatedController::tick(std::int64_t now_us, double t_s) {
  ++stats_.cycles;
  const FaultPlan& f = config_.faults;
  if (f.estop_at_s >= 0 && t_s >= f.estop_at_s && !orca::has_status(status_, StatusBit::emergency_stop)) {
    brake(StatusBit::emergency_stop);
  }
  if (f.motors_off_at_s >= 0 && t_s >= f.motors_off_at_s && !braked_) brake(StatusBit::motors_on);
  if (f.restart_at_s >= 0 && t_s >= f.restart_at_s && !restart_done_) {
    restart_done_ = true;
    start_session(now_us);
  }

  // The state sent last tick should have been answered by now.
  if (awaiting_ && awaiting_owed_ && latest_answered_ != awaiting_seq_) {
    ++session_missed_;
    ++stats_.missed;
  }
  awaiting_ = false;

  if (!accepted_ && now_us - last_hello_us_ >= kHelloRetryUs) send_hello(now_us);
  if (now_us - last_definitions_us_ >= kSecondUs) send_definitions(now_us);

  if (braked_) {
    servo_.stop();
  } else {
    servo_.step(reference_);
  }
  send_state(now_us);
}

void SimulatedController::send_state(std::int64_t now_us) {
  orca::RobotState s;
  s.session_id = session_id_;
  s.seq = seq_;
  s.t_ctrl_us = now_us;
  s.ack_cmd_seq = last_command_seq_;
  status_ &= ~(status_mask(StatusBit::external_control_active) | status_mask(StatusBit::in_hold));
  if (accepted_ && !braked_) status_ |= status_mask(StatusBit::external_control_active);
  if (in_hold_ || braked_) status_ |= status_mask(StatusBit::in_hold);
  s.status = status_;
  stats_.status = status_;
  s.late_count = session_late_;
  s.miss_count = session_missed_;
  s.q = servo_.q();
  s.qd = servo_.qd();
  s.q_ref_ctrl = servo_.applied_reference();

  const std::size_t slot = static_cast<std::uint32_t>(seq_) % kSentRing;
  sent_seq_[slot] = seq_;
  sent_us_[slot] = now_us;
  // Every state awaits its answer; a state sent before the accept arrived is not owed one.
  awaiting_ = true;
  awaiting_owed_ = accepted_;
  awaiting_seq_ = seq_;
  seq_ = static_cast<std::int32_t>(static_cast<std::uint32_t>(seq_) + 1);  // wraps

  const FaultPlan& f = config_.faults;
  const double t_s = static_cast<double>(now_us - run_start_us_) * 1e-6;
  if (silent(now_us)) {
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
  const labcomm::EncodeResult r = encoder_.write(tx_state_, s, scratch_);
  if (!r.ok()) return;
  std::size_t size = r.size;
  if (chance(f.corrupt)) {
    const auto at = std::uniform_int_distribution<std::size_t>(0, size - 1)(faults_rng_);
    scratch_[at] ^= static_cast<std::uint8_t>(std::uniform_int_distribution<int>(1, 255)(faults_rng_));
    ++stats_.corrupted;
  } else if (size > 1 && chance(f.truncate)) {
    size = std::uniform_int_distribution<std::size_t>(1, size - 1)(faults_rng_);
    ++stats_.truncated;
  }
  std::int64_t extra_us = 0;
  if (chance(f.reorder)) {
    extra_us = config_.period_us + config_.period_us / 4;  // goes out after the next state
    ++stats_.reordered;
  }
  // The round trip starts when the state leaves, not when this tick began (the servo step and the
  // encoding above are the controller's own time, as a UDP echo's client stamps just before it sends).
  sent_us_[slot] = monotonic_us();
  transmit(std::span(scratch_).first(size), now_us, extra_us);
  if (chance(f.duplicate)) {
    transmit(std::span(scratch_).first(size), now_us, extra_us);
    ++stats_.duplicated;
  }
  ++stats_.states_sent;
}

void SimulatedController::transmit(std::span<const std::uint8_t> bytes, std::int64_t now_us,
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
  const udp::SendResult r = socket_.send_to(bytes, config_.daemon);
  if (r.status != udp::SendStatus::sent) ++stats_.send_errors;
}

std::int64_t SimulatedController::next_release_us() const noexcept { return pending_.next_release_us(); }

void SimulatedController::release_due(std::int64_t now_us) {
  pending_.release_due(now_us, [this](std::span<const std::uint8_t> bytes) {
    const udp::SendResult r = socket_.send_to(bytes, config_.daemon);
    if (r.status != udp::SendStatus::sent) ++stats_.send_errors;
  });
}

void SimulatedController::drain(std::int64_t now_us) {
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
    handle_datagram(std::span(rx_buffer_).first(r.size), now_us);
  }
}

void SimulatedController::handle_datagram(std::span<const std::uint8_t> bytes, std::int64_t now_us) {
  labcomm::Received rx;
  if (decoder_.read_datagram(bytes, rx) != labcomm::Error::ok) {
    ++stats_.malformed;
    return;
  }
  if (rx.kind != labcomm::PacketKind::sample) return;  // VERSION / SAMPLE_DEF
  if (rx.is(rx_command_) && decoder_.decode(rx, rx_command_, command_scratch_) == labcomm::Error::ok) {
    handle_command(command_scratch_, now_us);
  } else if (rx.is(rx_session_) && decoder_.decode(rx, rx_session_, session_scratch_) == labcomm::Error::ok) {
    handle_session(session_scratch_);
  } else {
    ++stats_.malformed;
  }
}

void SimulatedController::handle_command(const orca::JointCommand& c, std::int64_t now_us) {
  if (!accepted_ || c.session_id != session_id_) {
    ++stats_.wrong_session;
    return;
  }
  if (!all_finite(c.q_ref) || !all_finite(c.qd_ref) || !all_finite(c.tau_ff) || c.mode < 0 || c.mode > 3) {
    ++stats_.malformed;
    return;
  }
  if (have_command_ && !orca::seq_newer(c.seq, last_command_seq_)) return;  // duplicate or older
  ++stats_.commands;
  if (std::vector<ReceivedCommand>* commands = config_.command_samples;
      commands != nullptr && commands->size() < commands->capacity()) {
    commands->push_back({now_us, c});
  }

  // Round trip of the state this command answers.
  const std::size_t slot = static_cast<std::uint32_t>(c.echo_state_seq) % kSentRing;
  if (sent_seq_[slot] == c.echo_state_seq && sent_us_[slot] != 0) {
    const std::int64_t rtt = now_us - sent_us_[slot];
    if (rtt_count_ == 0 || rtt < stats_.rtt_min_us) stats_.rtt_min_us = rtt;
    stats_.rtt_max_us = std::max(stats_.rtt_max_us, rtt);
    second_rtt_max_us_ = std::max(second_rtt_max_us_, rtt);
    rtt_sum_us_ += static_cast<double>(rtt);
    ++rtt_count_;
    std::vector<std::int64_t>* samples = config_.rtt_samples;
    if (samples != nullptr && samples->size() < samples->capacity()) samples->push_back(rtt);
  }
  if (awaiting_ && c.echo_state_seq == awaiting_seq_) {
    ++stats_.commands_on_time;
    latest_answered_ = c.echo_state_seq;
  } else {
    ++session_late_;
    ++stats_.late;
  }

  // The daemon must never step beyond the robot's speed limits (a small margin for rounding).
  if (have_command_) {
    for (std::size_t i = 0; i < orca::kJoints; ++i) {
      const double allowed = config_.servo.max_speed[i] * config_.period_us * 1e-6;
      if (std::abs(c.q_ref[i] - last_command_q_[i]) > allowed * (1 + 1e-9) + 1e-12) {
        ++stats_.speed_violations;
        break;
      }
    }
  }
  double speed = 0.0;
  for (const double v : c.qd_ref) speed = std::max(speed, std::abs(v));
  commanded_speed_.store(speed, std::memory_order_relaxed);
  have_command_ = true;
  last_command_seq_ = c.seq;
  last_command_q_ = c.q_ref;

  if (braked_) return;  // brakes on: references have no effect
  if (c.mode == static_cast<std::int32_t>(orca::CommandMode::hold)) {
    if (!in_hold_) reference_ = servo_.q();  // entering hold: stand still where the robot is
    in_hold_ = true;
  } else {
    reference_ = c.q_ref;
    in_hold_ = false;
  }
}

void SimulatedController::handle_session(const orca::Session& m) {
  if (m.session_id != session_id_) {
    ++stats_.wrong_session;
    return;
  }
  switch (static_cast<orca::SessionKind>(m.kind)) {
    case orca::SessionKind::accept:
      if (!accepted_) ++stats_.accepts;
      accepted_ = true;
      break;
    case orca::SessionKind::reject:
      ++stats_.rejects;
      accepted_ = false;
      if (config_.report != nullptr) {
        *config_.report << "session 0x" << std::hex << session_id_ << std::dec
                        << " rejected: " << m.text.view() << '\n';
      }
      break;
    case orca::SessionKind::bye:
      accepted_ = false;
      break;
    default:
      ++stats_.malformed;
  }
}

void SimulatedController::print_second(double t_s) {
  if (config_.report != nullptr) {
    const ControllerStats& a = second_start_;
    const ControllerStats& b = stats_;
    const std::uint64_t rtt_n = rtt_count_ - second_rtt_count_;
    const double rtt_mean = rtt_n > 0 ? (rtt_sum_us_ - second_rtt_sum_us_) / static_cast<double>(rtt_n) : 0.0;
    char line[400];
    std::snprintf(line, sizeof line,
                  "t=%6.1f s  session 0x%08x %-9s status 0x%02x  states %3llu lost %llu dup %llu reord %llu "
                  "corrupt %llu trunc %llu  commands %3llu on time %3llu late %llu missed %llu  "
                  "rtt mean/max %.2f/%.2f ms  overruns %llu\n",
                  t_s, static_cast<unsigned>(session_id_), accepted_ ? "accepted" : "waiting",
                  static_cast<unsigned>(status_),
                  static_cast<unsigned long long>(b.states_sent - a.states_sent),
                  static_cast<unsigned long long>(b.states_lost - a.states_lost),
                  static_cast<unsigned long long>(b.duplicated - a.duplicated),
                  static_cast<unsigned long long>(b.reordered - a.reordered),
                  static_cast<unsigned long long>(b.corrupted - a.corrupted),
                  static_cast<unsigned long long>(b.truncated - a.truncated),
                  static_cast<unsigned long long>(b.commands - a.commands),
                  static_cast<unsigned long long>(b.commands_on_time - a.commands_on_time),
                  static_cast<unsigned long long>(b.late - a.late),
                  static_cast<unsigned long long>(b.missed - a.missed), rtt_mean * 1e-3,
                  static_cast<double>(second_rtt_max_us_) * 1e-3,
                  static_cast<unsigned long long>(b.overruns - a.overruns));
    *config_.report << line << std::flush;
  }
  second_start_ = stats_;
  second_rtt_count_ = rtt_count_;
  second_rtt_sum_us_ = rtt_sum_us_;
  second_rtt_max_us_ = 0;
}

}  // namespace cellguard::sim
