#include "control/safety_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "control/evasion.hpp"
#include "control/point_filters.hpp"
#include "control/reference_limiter.hpp"
#include "control/task_release.hpp"

namespace cellguard::control {
namespace {

// When the recovery phase hands back to the task's trajectory (see step 6).
constexpr double kRecoveryPositionTolerance = 1e-3;     // m
constexpr double kRecoveryOrientationTolerance = 1e-2;  // rad
constexpr double kRecoveryOvertimeS = 5.0;              // s after the move's own duration

struct OverrideCause {
  OverrideReason reason = OverrideReason::kNone;
  int spot = -1;
};

bool reading_is_fault(const SpotDistance& reading) noexcept {
  switch (reading.kind) {
    case ReadingKind::kValid:
      return !(std::isfinite(reading.distance) && reading.distance >= 0.0);
    case ReadingKind::kNothingInRange:
    case ReadingKind::kMinimumRange:
    case ReadingKind::kImplausibleJump:
      return false;
    case ReadingKind::kFault:
      return true;
  }
  return true;  // an unknown kind is never "no obstacle"
}

// A stale frame or a spot fault; the frame must hold one reading per configured spot.
OverrideCause find_sensing_fault(const ControllerConfig& config, const CycleInput& input) noexcept {
  if (!(input.sensor_age_s <= config.params.sensor_stale_s)) return {OverrideReason::kSensorStale, -1};
  for (int i = 0; i < input.spot_count; ++i) {
    if (reading_is_fault(input.spots[i])) return {OverrideReason::kSpotFault, i};
  }
  return {};
}

bool spot_count_matches(const ControllerConfig& config, const CycleInput& input) noexcept {
  const int configured = static_cast<int>(config.cell.spots.spots.size());
  return input.spot_count == configured && configured <= kMaxSpots;
}

// Nothing that reads as a fault, and a frame young enough: what start-up waits for.
bool sensing_usable(const ControllerConfig& config, const CycleInput& input) noexcept {
  return spot_count_matches(config, input) &&
         find_sensing_fault(config, input).reason == OverrideReason::kNone;
}

// The causes of a protective stop, most fundamental first. Called every cycle, after the detection.
OverrideCause find_override(const ControllerConfig& config, const CycleInput& input, bool joints_finite,
                            const DetectionResult& detection) noexcept {
  const ControllerParams& params = config.params;
  if (!joints_finite || !std::isfinite(input.time_s) || !spot_count_matches(config, input)) {
    return {OverrideReason::kInvalidInput, -1};
  }
  if (const OverrideCause sensing = find_sensing_fault(config, input);
      sensing.reason != OverrideReason::kNone) {
    return sensing;
  }
  // A reading inside the minimum range, in the fold-back zone or an unexplained jump that the detection
  // counted at d_min (the cell model may explain one: then it is the robot or a fixture, not a person).
  if (detection.forced_spot >= 0) return {OverrideReason::kMinimumRange, detection.forced_spot};
  if (input.consecutive_overruns >= std::max(1, params.max_consecutive_overruns)) {
    return {OverrideReason::kDeadlineOverrun, -1};
  }
  return {};
}

void clear_detection(int spots, DetectionResult& detection) noexcept {
  detection.count = 0;
  detection.cdf_n = 0.0;
  detection.cdf_n_spot = -1;
  detection.faults = spots;
  detection.occluded = 0;
  detection.forced_spot = -1;
  for (Vector3& v : detection.link_vector) v.setZero();
  detection.fate.fill(PointFate::kFault);
  detection.expected_m.fill(std::numeric_limits<double>::quiet_NaN());
}

TaskPose tcp_pose(const KinematicsData& data) noexcept {
  TaskPose pose;
  pose.position = data.frame[kTcpFrame].translation();
  pose.orientation = Quaternion(data.frame[kTcpFrame].linear());
  pose.orientation.normalize();
  return pose;
}

// The reference the controller was following, held when the task is suspended.
TaskPose current_reference(const ControllerState& state, const TaskTrajectory& task,
                           const TaskPose& commanded) noexcept {
  switch (state.phase) {
    case TaskPhase::kRunning:
      return task.sample(state.task_time_s).pose;
    case TaskPhase::kApproach:
    case TaskPhase::kRecovering:
      if (state.recovery_planned) return state.recovery_move.sample(state.recovery_time_s).pose;
      return commanded;
    case TaskPhase::kSuspended:
      return state.held_reference;
    case TaskPhase::kStopped:
    case TaskPhase::kWaiting:
      return commanded;
  }
  return commanded;
}

// The one way to answer "hold": the last reference at zero speed, with the reason and the spot.
void answer_hold(const JointVector& q_ref, OverrideReason reason, int spot, DangerLevel level,
                 TaskPhase phase, CycleOutput& output) noexcept {
  output.hold = true;
  output.q_ref = q_ref;
  output.qd_ref.setZero();
  output.override_reason = reason;
  output.override_spot = spot;
  output.level = level;
  output.phase = phase;
}

ClikParams clik_params(const ControllerParams& params) noexcept {
  ClikParams clik;
  clik.high_rows = params.high_rows;
  clik.low_rows = params.low_rows;
  clik.k_high = params.k_high;
  clik.k_low = params.k_low;
  clik.damping.lambda_max = params.damping_lambda;
  clik.damping.threshold = params.singular_threshold;
  // The feedback of each task returns at most at the recovery speeds (see ClikParams).
  clik.max_linear_correction = params.recovery.linear_speed;
  clik.max_angular_correction = params.recovery.angular_speed;
  return clik;
}

}  // namespace

ControllerModel make_controller_model(const ControllerConfig& config) noexcept {
  const ControllerParams& params = config.params;
  const double period = params.period_s;
  ControllerModel model;
  model.limits = make_reference_limits(config.cell.robot, params.velocity_scale, params.position_margin,
                                       params.max_acceleration);
  model.evasion.lower = model.limits.lower;
  model.evasion.upper = model.limits.upper;
  model.evasion.margin = params.evasion_joint_margin;
  model.evasion.max_offset = params.evasion_max_offset;
  model.clik = clik_params(params);
  model.cdf_release_decay = params.cdf_release_s > 0.0 ? std::exp(-period / params.cdf_release_s) : 0.0;
  model.detection.reading_lag_cycles = reading_lag_cycles(config.cell.detection.reading_lag, period);
  model.detection.cover_window_cycles = period > 0.0 ? static_cast<int>(std::ceil(kCoverWindow / period)) : 0;
  const int confirm_cycles =
      period > 0.0 ? static_cast<int>(std::ceil(params.presence.confirm_s / period - 1e-9)) : 1;
  model.presence_confirm_cycles = std::max(1, confirm_cycles);
  const MotionLimits& task_limits = config.task.spec().limits;
  model.task_ramp_s = std::max(task_limits.linear_speed / task_limits.linear_accel,
                               task_limits.angular_speed / task_limits.angular_accel);
  return model;
}

void SafetyController::reset(ControllerState& state, const JointVector& q_measured) noexcept {
  state = ControllerState{};
  state.initialised = true;
  state.q_ref = q_measured;
  state.q_task = q_measured;
  state.phase = TaskPhase::kWaiting;
}

bool SafetyController::recovery_would_release(const ControllerConfig& config, const JointVector& q,
                                              const Vector3& from, const Vector3& to, double m) noexcept {
  const ControllerParams& params = config.params;
  const CellModel& cell = config.cell;
  if (detection_.count == 0) return false;
  const Vector3 way = to - from;
  const double length = way.norm();
  if (!(length > kRecoveryPositionTolerance)) return false;
  // The rate the recovery would start with: the tool along the way back at the recovery speed.
  const ClikParams& clik = model_.clik;
  const Jacobian selected = select_rows(frame_jacobian(commanded_, kTcpFrame), clik.high_rows);
  damped_pseudo_inverse(selected, count_rows(clik.high_rows), clik.damping, recovery_inverse_);
  TaskVector velocity = TaskVector::Zero();
  velocity.head<3>() = way * (params.recovery.linear_speed / length);
  const JointVector qd = recovery_inverse_.inverse * velocity;
  update_kinematics(cell.robot, q, qd, predicted_);
  update_wire_segments(cell.wire, predicted_, predicted_segments_);
  for (int p = 0; p < detection_.count; ++p) {
    const FieldSample field =
        danger_field(predicted_segments_.view(), detection_.point[static_cast<std::size_t>(p)].position,
                     cell.detection.gains);
    if (release_factor(field.cdf, params.delta_th, params.epsilon) < m) return true;
  }
  return false;
}

// The cycle in the paper's order. Each phase below is one function; a phase that answers the cycle by
// itself (no pose to start from, sensing not ready, a stale robot state, a protective stop) returns true
// from its check and the step ends there.
void SafetyController::step(const ControllerConfig& config, const CycleInput& input, ControllerState& state,
                            CycleOutput& output) noexcept {
  output = CycleOutput{};
  // Another snapshot is another object: the daemon frees a snapshot only once the control thread has moved
  // past it (daemon/handoff/snapshot.hpp), so a new one never takes the address of the one in use.
  if (&config != model_source_) {
    model_ = make_controller_model(config);
    model_source_ = &config;
  }
  if (!start_bumpless(input, state, output)) return;
  const bool joints_finite = input.q.allFinite() && input.qd.allFinite();
  const bool readings_usable = sense(config, input, joints_finite, state, output);
  const JointVector qd_evasion = evade(config, readings_usable, state, output);
  const ReleaseFactors release = release_task(config, state, output);

  // The CLIK closes its loop on the commanded pose (paper Fig. 5).
  update_kinematics(config.cell.robot, state.q_ref, state.qd_ref, commanded_);
  const TaskPose commanded = tcp_pose(commanded_);
  output.x_pos = commanded.position;

  if (answered_by_override(config, input, joints_finite, state, output)) return;
  const ChosenReference chosen = choose_reference(config, input, commanded, release, state, output);
  form_command(config, input, qd_evasion, release, commanded, chosen, state, output);
}

bool SafetyController::start_bumpless(const CycleInput& input, ControllerState& state,
                                      CycleOutput& output) noexcept {
  if (state.initialised) {
    // The reference the robot was really sent, when the link sent its own in place of the last answer.
    if (input.link_reference) {
      state.q_ref = input.link_q_ref;
      state.qd_ref = input.link_qd_ref;
    }
    return true;
  }
  if (!input.q.allFinite()) {
    // No pose to start bumpless from: nothing may be commanded.
    answer_hold(JointVector::Zero(), OverrideReason::kInvalidInput, -1, DangerLevel::kStop,
                TaskPhase::kStopped, output);
    return false;
  }
  reset(state, input.q);
  return true;
}

bool SafetyController::sense(const ControllerConfig& config, const CycleInput& input, bool joints_finite,
                             ControllerState& state, CycleOutput& output) noexcept {
  const CellModel& cell = config.cell;
  // 1. Kinematics at the measured state: frames, wire-model segments (the Jacobians of (14) follow in 4).
  const int configured = static_cast<int>(cell.spots.spots.size());
  const bool readings_usable = joints_finite && input.spot_count == configured && configured <= kMaxSpots;
  if (joints_finite) {
    // The field sees the robot as fast as it would move without the presence limit: the limit bounds what
    // the spots cannot see, and must not lower the danger of what they do (docs/safety-case.md).
    update_kinematics(cell.robot, input.q, input.qd + state.presence_withheld, measured_);
    update_wire_segments(cell.wire, measured_, segments_);
  }

  // 2.-3. Detected points, danger field, per-link vectors (8) and CDF_n.
  if (readings_usable) {
    evaluate_detections(
        cell, measured_, segments_,
        std::span<const SpotDistance>(input.spots.data(), static_cast<std::size_t>(configured)),
        model_.detection, state.spot_memory, detection_);
  } else {
    clear_detection(std::min(configured, kMaxSpots), detection_);
  }
  output.cdf_n = detection_.cdf_n;
  output.cdf_n_spot = detection_.cdf_n_spot;
  output.link_vector = detection_.link_vector;
  output.detected_points = detection_.count;
  for (int p = 0; p < detection_.count; ++p) {
    const DetectedPoint& point = detection_.point[static_cast<std::size_t>(p)];
    if (point.forced && point.spot >= 0 && point.spot < kMaxSpots) output.forced_spots.set(point.spot);
  }
  output.fate = detection_.fate;
  output.expected_m = detection_.expected_m;
  return readings_usable;
}

JointVector SafetyController::evade(const ControllerConfig& config, bool readings_usable,
                                    const ControllerState& state, CycleOutput& output) noexcept {
  const ControllerParams& params = config.params;
  // 4. Evasion: virtual torques (14)(15) at the measured state, admittance filter (16).
  output.sigma = readings_usable
                     ? virtual_torques(measured_, config.cell.wire, segments_, detection_.link_vector)
                     : JointVector::Zero();
  return bound_evasion(
      admittance_step(state.qd_evasion, output.sigma, params.mass, params.damping, params.period_s),
      state.q_ref, state.q_task, model_.evasion);
}

SafetyController::ReleaseFactors SafetyController::release_task(const ControllerConfig& config,
                                                                ControllerState& state,
                                                                CycleOutput& output) noexcept {
  const ControllerParams& params = config.params;
  // 5. (first half) Task release factors (19)(21), on CDF_n with a fast attack and a slow release: a rise
  // counts at once, a fall only as fast as the hold decays. A point flickering at the edge of the range,
  // or a person stepping from one spot's beam into the gap next to it, does not give the task back for a
  // cycle and take it away again.
  const double decay = model_.cdf_release_decay;
  // Hysteresis as a backlash: the held value stays until the measured one has fallen the hysteresis
  // fraction below it, so a level is left only that far below its boundary; entering one never waits.
  const double measured = detection_.cdf_n;
  const double backlash =
      std::min(state.cdf_n_held, measured * (1.0 + std::max(0.0, params.level_hysteresis)));
  const double held_cdf =
      std::isfinite(measured) ? std::max({measured, backlash, state.cdf_n_held * decay}) : measured;
  state.cdf_n_held = std::isfinite(held_cdf) ? held_cdf : state.cdf_n_held;
  output.cdf_n_measured = detection_.cdf_n;
  output.cdf_n = held_cdf;
  ReleaseFactors release;
  release.m = release_factor(held_cdf, params.delta_th, params.epsilon);
  release.f = release_factor(held_cdf, params.delta_th_f, params.epsilon_f);
  output.m = release.m;
  output.f = release.f;
  return release;
}

bool SafetyController::answered_by_override(const ControllerConfig& config, const CycleInput& input,
                                            bool joints_finite, ControllerState& state,
                                            CycleOutput& output) noexcept {
  const ControllerParams& params = config.params;
  const ReferenceLimits& limits = model_.limits;
  const double period = params.period_s;
  // 8. (decided here, before a command is formed) Safety overrides: a cause latches the protective stop;
  // it is released once every cause has stayed clear for stop_clear_s, through the recovery phase.
  const OverrideCause cause = find_override(config, input, joints_finite, detection_);
  // Start-up: until the sensing has delivered ready_frames usable frames in a row the controller waits at
  // the start pose. Not a latched stop: the approach starts as soon as the sensing is ready.
  if (!state.sensing_ready) {
    state.ready_cycles = sensing_usable(config, input) ? state.ready_cycles + 1 : 0;
    state.sensing_ready = state.ready_cycles >= std::max(1, params.ready_frames);
    if (state.sensing_ready) state.phase = TaskPhase::kApproach;
  }
  if (!state.sensing_ready) {
    answer_hold(state.q_ref, OverrideReason::kSensingNotReady, cause.spot, DangerLevel::kWaiting,
                TaskPhase::kWaiting, output);
    output.task_time_s = state.task_time_s;
    return true;
  }
  if (cause.reason != OverrideReason::kNone) {
    if (state.phase != TaskPhase::kStopped) {
      state.suspended_at = config.task.sample(state.task_time_s).pose;  // x_d,s: the task clock is frozen
      state.recovery_planned = false;
      state.phase = TaskPhase::kStopped;
    }
    state.stop_reason = cause.reason;
    state.stop_spot = cause.spot;
    state.stop_clear_since_s = -1.0;
  } else if (state.phase == TaskPhase::kStopped) {
    if (state.stop_clear_since_s < 0.0) state.stop_clear_since_s = input.time_s;
    if (input.time_s - state.stop_clear_since_s >= params.stop_clear_s) {
      state.phase = TaskPhase::kRecovering;
      state.recovery_planned = false;
      state.stop_reason = OverrideReason::kNone;
      state.stop_spot = -1;
      state.stop_clear_since_s = -1.0;
    }
  }
  output.task_time_s = state.task_time_s;

  // No fresh robot state: hold the last reference, integrate nothing, latch nothing for this reason.
  if (!(input.robot_state_age_s <= params.robot_stale_s)) {
    const bool stopped = state.phase == TaskPhase::kStopped;
    answer_hold(state.q_ref, stopped ? state.stop_reason : OverrideReason::kRobotStale,
                stopped ? state.stop_spot : -1, DangerLevel::kStop, state.phase, output);
    return true;
  }

  if (state.phase != TaskPhase::kStopped) return false;
  // Protective stop: decelerate along the path within the acceleration limits, then hold.
  const LimitedReference braked =
      limit_reference(limits, period, state.q_ref, state.qd_ref, braking_rate(limits, period, state.qd_ref));
  state.q_ref = braked.q;
  state.qd_ref = braked.qd;
  state.qd_evasion.setZero();  // the filter restarts from rest after the stop
  output.q_ref = braked.q;
  output.qd_ref = braked.qd;
  output.limited = braked.limited;
  output.limit_reasons = braked.limited ? kLimitJoints : kLimitNone;
  state.presence_withheld.setZero();
  output.override_reason = state.stop_reason;
  output.override_spot = state.stop_spot;
  output.level = DangerLevel::kStop;
  output.phase = TaskPhase::kStopped;
  return true;
}

SafetyController::ChosenReference SafetyController::choose_reference(
    const ControllerConfig& config, const CycleInput& input, const TaskPose& commanded,
    const ReleaseFactors& release, ControllerState& state, CycleOutput& output) noexcept {
  const ControllerParams& params = config.params;
  const double period = params.period_s;
  const double m = release.m;
  const double f = release.f;
  ChosenReference chosen;
  // 6. Suspension and recovery: choose the reference fed to the CLIK.
  if (m < 1.0) {
    if (state.phase != TaskPhase::kSuspended) {
      state.held_reference = current_reference(state, config.task, commanded);
      state.suspended_at = config.task.sample(state.task_time_s).pose;
      state.phase = TaskPhase::kSuspended;
    }
  } else if (state.phase == TaskPhase::kSuspended) {
    if (params.recovery_wait &&
        recovery_would_release(config, input.q, commanded.position, state.suspended_at.position, m)) {
      // The person who made the task give way is still counted near the way back: waiting where the arm
      // is keeps it from lunging towards them and being sent back by the next rise of the field.
      state.held_reference = commanded;
    } else {
      state.phase = TaskPhase::kRecovering;
      state.recovery_planned = false;
    }
  }
  output.phase = state.phase;
  switch (state.phase) {
    case TaskPhase::kApproach:
    case TaskPhase::kRecovering: {
      if (!state.recovery_planned) {
        // From x_d,r (the commanded pose now) to x_d,s, at the recovery limits.
        state.suspended_at = config.task.sample(state.task_time_s).pose;
        state.recovery_move = PoseMove(commanded, state.suspended_at, params.recovery);
        state.recovery_time_s = 0.0;
        state.recovery_planned = true;
      }
      chosen.reference = state.recovery_move.sample(state.recovery_time_s);
      // The recovery ends when the commanded pose is back on x_d,s (paper Sec. IV-C), not merely when the
      // move's time is up: the CLIK lags the move by about v / K_H. The orientation counts only while its
      // task is active (f = 1), and a move that cannot be completed ends after kRecoveryOvertimeS.
      const bool move_done = state.recovery_time_s >= state.recovery_move.duration();
      const bool position_back =
          (chosen.reference.pose.position - commanded.position).norm() <= kRecoveryPositionTolerance;
      const bool orientation_back =
          f < 1.0 || orientation_error(chosen.reference.pose.orientation, commanded.orientation).norm() <=
                         kRecoveryOrientationTolerance;
      const bool overtime = state.recovery_time_s >= state.recovery_move.duration() + kRecoveryOvertimeS;
      const bool arrived = move_done && ((position_back && orientation_back) || overtime);
      state.recovery_time_s += period;
      chosen.recovery_clock_step = period;
      if (arrived) {
        // The task restarts where it was suspended from the next cycle on.
        state.phase = TaskPhase::kRunning;
        state.recovery_planned = false;
        state.task_rate = 0.0;
      }
      break;
    }
    case TaskPhase::kRunning: {
      // After a recovery the task may restart in the middle of a move: its clock speeds up from 0 to 1
      // within the task's own acceleration limits instead of asking for the path speed at once.
      const double ramp_s = model_.task_ramp_s;
      state.task_rate = ramp_s > 0.0 ? std::min(1.0, state.task_rate + period / ramp_s) : 1.0;
      chosen.reference = config.task.sample(state.task_time_s);
      chosen.reference.linear_velocity *= state.task_rate;
      chosen.reference.angular_velocity *= state.task_rate;
      chosen.task_clock_step = period * state.task_rate;
      state.task_time_s += chosen.task_clock_step;
      break;
    }
    case TaskPhase::kSuspended:
    case TaskPhase::kStopped:
    case TaskPhase::kWaiting:
      chosen.reference.pose = state.held_reference;  // x_d = x_d,s, xd_dot = 0
      break;
  }

  return chosen;
}

void SafetyController::form_command(const ControllerConfig& config, const CycleInput& input,
                                    const JointVector& qd_evasion, const ReleaseFactors& release,
                                    const TaskPose& commanded, const ChosenReference& chosen,
                                    ControllerState& state, CycleOutput& output) noexcept {
  const ControllerParams& params = config.params;
  const CellModel& cell = config.cell;
  const double period = params.period_s;
  const double m = release.m;
  const double f = release.f;
  const TaskReference& reference = chosen.reference;
  // 5. (second half) Prioritised CLIK with the release factors.
  ClikInput clik_input;
  clik_input.jacobian = frame_jacobian(commanded_, kTcpFrame);
  clik_input.error.head<3>() = reference.pose.position - commanded.position;
  clik_input.error.tail<3>() = orientation_error(reference.pose.orientation, commanded.orientation);
  clik_input.velocity.head<3>() = reference.linear_velocity;
  clik_input.velocity.tail<3>() = reference.angular_velocity;
  clik_input.evasion = qd_evasion;
  clik_input.m = m;
  clik_input.f = f;
  ClikOutput clik_output;
  clik_.compute(model_.clik, clik_input, clik_output);

  // 7. Reference limiting: first the presence limit (a person counted within reach in the last hold_s:
  // every robot point below the contact speed of the body regions that can be at its height), a factor on
  // the task's share of the rate; then the limiter's joint bounds, so that slowing down keeps within the
  // acceleration limits.
  JointVector qd_desired = clik_output.qd;
  const PresenceLimitParams& presence = params.presence;
  // A person counted for a cycle or two is a glitch of a reading (noise near the end of the range; a body
  // stays for many sensor updates of 38-48 ms): the limit takes a count that held confirm_s.
  const bool within_reach =
      presence.enabled && person_within_reach(cell.robot, commanded_, detection_, presence.reach_m);
  state.presence_streak = within_reach ? state.presence_streak + 1 : 0;
  if (state.presence_streak >= model_.presence_confirm_cycles) {
    state.presence_seen = true;
    state.presence_seen_s = input.time_s;
  }
  output.presence_engaged =
      presence.enabled && state.presence_seen && input.time_s - state.presence_seen_s <= presence.hold_s;
  double presence_factor = 1.0;
  state.presence_withheld.setZero();
  if (output.presence_engaged) {
    // The evasion's share of the rate (eq. 22 without the task's term) is kept: it moves away from the
    // person the spots count. The task's share gives way.
    const JointVector task_share = m * clik_output.qd_task;
    const JointVector evasion_share = clik_output.qd - task_share;
    const PresenceScale scaled = presence_scale(presence, cell.robot, commanded_, evasion_share, task_share);
    qd_desired = evasion_share + scaled.scale * task_share;
    state.presence_withheld = (1.0 - scaled.scale) * task_share;
    presence_factor = scaled.scale;
    output.presence_speed_limit = scaled.lowest_limit_mps;
  }
  // The clocks follow the factor: a reference that ran ahead of a slowed arm would leave a lag that the
  // next cycles chase.
  if (presence_factor < 1.0) {
    state.task_time_s += chosen.task_clock_step * (presence_factor - 1.0);
    state.recovery_time_s += chosen.recovery_clock_step * (presence_factor - 1.0);
  }
  const LimitedReference limited =
      limit_reference(model_.limits, period, state.q_ref, state.qd_ref, qd_desired);
  state.q_ref = limited.q;
  state.qd_ref = limited.qd;
  state.qd_evasion = qd_evasion;
  // The evasion bound is measured from where the task had the arm while it was fully held.
  if (m == 1.0 && f == 1.0) state.q_task = limited.q;

  output.q_ref = limited.q;
  output.qd_ref = limited.qd;
  output.limit_reasons = static_cast<std::uint8_t>((limited.limited ? kLimitJoints : kLimitNone) |
                                                   (presence_factor < 1.0 ? kLimitPresence : kLimitNone));
  output.limited = output.limit_reasons != kLimitNone;
  output.qd_evasion = qd_evasion;
  output.e_pos = clik_input.error.head<3>();
  output.e_ori = clik_input.error.tail<3>();
  output.x_pos_desired = reference.pose.position;
  output.level = classify_danger(m, f, false);
}

}  // namespace cellguard::control
