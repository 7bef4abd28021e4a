#include "daemon/runtime/control_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "daemon/rt/monotonic_clock.hpp"
#include "drivers/cyclelog/cycle_record_fill.hpp"
#include "drivers/orca/joint_conversion.hpp"
#include "drivers/sensing/spot_distances.hpp"

namespace cellguard::runtime {
namespace {

constexpr double kNsToS = 1e-9;

}  // namespace

ControlLoop::ControlLoop(ControlLoopIo io, rt::MonotonicClock& clock, std::int64_t period_ns)
    : io_(io), clock_(clock), period_ns_(period_ns) {}

void ControlLoop::cycle() noexcept {
  if (deadline_ns_ == 0) deadline_ns_ = clock_.now_ns() + period_ns_;
  const bool woken = io_.state_ready.wait_until(deadline_ns_) == rt::WakeSignal::Wait::kSignalled;
  const std::int64_t woke_ns = clock_.now_ns();
  bool fresh = false;
  if (woken && io_.robot.try_read(robot_) && robot_.sequence != last_robot_sequence_) {
    fresh = true;
    last_robot_sequence_ = robot_.sequence;
  }
  const std::int64_t release_ns = fresh ? robot_.timestamp_ns : deadline_ns_;
  deadline_ns_ =
      fresh ? woke_ns + period_ns_ + kDeadlineMarginNs : std::max(deadline_ns_ + period_ns_, woke_ns);
  compute(release_ns, woke_ns, fresh);
}

void ControlLoop::run(const std::atomic<bool>& stop, const std::atomic<bool>& stall) noexcept {
  while (!stop.load(std::memory_order_relaxed)) {
    if (stall.load(std::memory_order_relaxed)) {
      clock_.sleep_until_ns(clock_.now_ns() + kStallStepNs);
      continue;
    }
    cycle();
  }
  io_.stats.publish(clock_.now_ns());  // the final figures, for the status after the stop
}

void ControlLoop::compute(std::int64_t release_ns, std::int64_t woke_ns, bool fresh) noexcept {
  // The configuration snapshot is taken once per cycle: a reload takes effect at a cycle boundary.
  const handoff::SnapshotView<control::ControllerConfig> config = io_.config.acquire();
  if (!config) return;
  input_.time_s = static_cast<double>(woke_ns) * kNsToS;
  if (config.version != config_version_) {
    // The cycle a reload takes effect at, in the log (replay: the configuration changes here).
    if (config_version_ != 0) {
      emit_event(input_.time_s, cyclelog::EventKind::kReloadApplied,
                 static_cast<std::int64_t>(config.version), -1, "configuration reloaded");
    }
    config_version_ = config.version;
  }

  // What this thread does to the controller outside its step goes into the record, so that a replay does
  // the same (docs/replay.md).
  cyclelog::RawInputs raw;
  raw.config_version = static_cast<std::int64_t>(config_version_);
  if (fresh) {
    const RobotSample& robot = robot_.value;
    if (!has_robot_state_ || robot.session_id != session_id_) {
      // A new session: start bumpless from where the robot is.
      control::SafetyController::reset(state_, orca::to_control(robot.state.q));
      raw.controller_reset = true;
      session_id_ = robot.session_id;
      has_robot_state_ = true;
    }
    if (robot.link_rearms != link_rearms_) {
      link_rearms_ = robot.link_rearms;
      emit_event(input_.time_s, cyclelog::EventKind::kNote, static_cast<std::int64_t>(link_rearms_), -1,
                 "link re-armed by cellguard reset");
    }
    input_.q = orca::to_control(robot.state.q);
    input_.qd = orca::to_control(robot.state.qd);
    // The link braked on its own (this thread answered late or said hold): the step continues from what
    // was sent (CycleInput::link_reference).
    input_.link_reference = robot.sent_substituted && state_.initialised;
    if (input_.link_reference) {
      input_.link_q_ref = orca::to_control(robot.sent_q_ref);
      input_.link_qd_ref = orca::to_control(robot.sent_qd_ref);
      raw.link_reference = true;
      raw.link_q_ref = robot.sent_q_ref;
      raw.link_qd_ref = robot.sent_qd_ref;
      ++adopted_references_;
    }
  } else {
    input_.link_reference = false;  // only a fresh state says what the link sent
    ++stale_cycles_;
    io_.stats.add_missed_messages();
  }
  input_.robot_state_fresh = fresh;
  input_.robot_state_age_s =
      has_robot_state_ ? static_cast<double>(woke_ns - robot_.value.received_ns) * kNsToS : INFINITY;

  // A read that gives up (the writer kept overwriting the slot) keeps the last good frame: its age
  // decides, as for a frame that did not come. A lost DAQ is never a usable frame.
  if (!io_.sensor.try_read(sensor_)) ++failed_sensor_reads_;
  const bool daq_lost = io_.daq_lost.load(std::memory_order_relaxed);
  const bool has_sensor = sensor_.valid() && !daq_lost;
  if (has_sensor) {
    input_.sensor_sequence = sensor_.sequence;
    input_.sensor_age_s = static_cast<double>(woke_ns - sensor_.timestamp_ns) * kNsToS;
    input_.spot_count = sensing::to_spot_distances(sensor_.value.frame, input_.spots);
  } else {
    input_.sensor_age_s = INFINITY;  // never "no obstacle": a stale frame stops the robot
    input_.spot_count = static_cast<int>(config->cell.spots.spots.size());
    for (auto& spot : input_.spots) spot = control::SpotDistance{};  // kFault
  }
  input_.consecutive_overruns = consecutive_overruns_;

  if (has_robot_state_) {
    controller_.step(*config, input_, state_, output_);
  } else {
    output_ = control::CycleOutput{};
    output_.hold = true;
    output_.level = control::DangerLevel::kStop;
    output_.phase = control::TaskPhase::kStopped;
  }

  if (late_cycles_.load(std::memory_order_acquire) > 0) {
    late_cycles_.fetch_sub(1, std::memory_order_relaxed);
    clock_.sleep_until_ns(clock_.now_ns() + late_ns_.load(std::memory_order_relaxed));
  }

  CommandSample command;
  command.q_ref = orca::to_wire(output_.q_ref);
  command.qd_ref = orca::to_wire(output_.qd_ref);
  command.hold = output_.hold || !has_robot_state_;
  command.answers_seq = robot_.value.state.seq;
  command.session_id = session_id_;
  command.woke_ns = woke_ns;
  io_.command.publish(command, clock_.now_ns());
  if (fresh) io_.command_ready.post();

  const std::int64_t done_ns = clock_.now_ns();
  const double t = input_.time_s;
  if (output_.override_reason != last_override_) {
    if (last_override_ != control::OverrideReason::kNone) {
      emit_event(t, cyclelog::EventKind::kOverrideEnd, static_cast<std::int64_t>(last_override_), -1,
                 control::to_string(last_override_));
    }
    if (output_.override_reason != control::OverrideReason::kNone) {
      emit_event(t, cyclelog::EventKind::kOverrideBegin, static_cast<std::int64_t>(output_.override_reason),
                 output_.override_spot, control::to_string(output_.override_reason));
    }
    last_override_ = output_.override_reason;
  }

  raw.cycle = static_cast<std::int64_t>(cycles_);
  raw.counts = {sensor_.value.counts.data(), has_sensor ? sensor_.value.count : 0u};
  raw.robot_seq = robot_.value.state.seq;
  raw.robot_time_s = static_cast<double>(robot_.value.state.t_ctrl_us) * 1e-6;
  raw.robot_status = robot_.value.state.status;
  raw.min_separation_m = has_sensor ? sensor_.value.min_separation_m : std::nan("");
  raw.truth = {sensor_.value.truth.data(), has_sensor ? sensor_.value.truth_count : 0u};
  raw.truth_separation_m = {sensor_.value.truth_separation_m.data(), raw.truth.size()};
  if (has_sensor) {
    raw.sep_region = sensor_.value.sep_region;
    raw.approach_speed_mps = sensor_.value.approach_speed_mps;
  }
  raw.compute_ns = done_ns - woke_ns;
  raw.wakeup_latency_ns = std::max<std::int64_t>(0, woke_ns - release_ns);
  const sensing::SensingFrame& frame = sensor_.value.frame;
  if (!io_.records.try_push_with([&](cyclelog::CycleRecord& slot) noexcept {
        cyclelog::fill_record(raw, input_, output_, frame, slot);
      })) {
    io_.stats.add_dropped_records();
  }

  ++cycles_;
  if (cycles_ % 25 == 0 || output_.level == control::DangerLevel::kStop) {
    ControlStatus status;
    status.cycles = cycles_;
    status.cdf_n = output_.cdf_n;
    status.m = output_.m;
    status.f = output_.f;
    status.level = output_.level;
    status.phase = output_.phase;
    status.override_reason = output_.override_reason;
    status.limit_reasons = output_.limit_reasons;
    status.override_spot = output_.override_spot;
    status.cdf_n_spot = output_.cdf_n_spot;
    status.e_pos_m = output_.e_pos.norm();
    status.e_ori_rad = output_.e_ori.norm();
    status.robot_state_seen = has_robot_state_;
    status.config_version = config_version_;
    status.spot_count = static_cast<std::uint32_t>(frame.spot_count);
    std::copy_n(frame.spots.begin(), std::min<std::size_t>(frame.spot_count, status.spots.size()),
                status.spots.begin());
    status.fate = output_.fate;
    status.expected_m = output_.expected_m;
    io_.status.publish(status, done_ns);
  }
  // An overrun: the cycle ended after its answer was due (the link brakes on its own after
  // kAnswerDeadlineNs), or after the next cycle was due. N in a row stop the robot (next cycle).
  const std::int64_t due_ns = fresh ? kAnswerDeadlineNs : period_ns_;
  consecutive_overruns_ = done_ns - release_ns > due_ns ? consecutive_overruns_ + 1 : 0;
  io_.heartbeat.fetch_add(1, std::memory_order_relaxed);
  io_.stats.record_cycle(release_ns, std::max<std::int64_t>(0, woke_ns - release_ns), done_ns - woke_ns,
                         consecutive_overruns_ > 0 ? 1 : 0,
                         static_cast<std::uint32_t>(consecutive_overruns_));
}

void ControlLoop::emit_event(double t, cyclelog::EventKind kind, std::int64_t value, int spot,
                             const char* text) noexcept {
  (void)io_.events.try_push_with([&](cyclelog::LogEvent& event) noexcept {
    event.t_s = t;
    event.kind = static_cast<std::int32_t>(kind);
    event.value = value;
    event.spot = spot;
    (void)event.text.assign(
        std::string_view(text, std::strlen(text)).substr(0, cyclelog::kEventTextCapacity));
  });
}

}  // namespace cellguard::runtime
