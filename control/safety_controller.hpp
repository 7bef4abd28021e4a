#pragma once

#include <array>

#include "control/cell_model.hpp"
#include "control/cycle.hpp"
#include "control/damped_pseudoinverse.hpp"
#include "control/detection.hpp"
#include "control/evasion.hpp"
#include "control/kinematics.hpp"
#include "control/presence_limit.hpp"
#include "control/prioritized_clik.hpp"
#include "control/reference_limiter.hpp"
#include "control/task_trajectory.hpp"
#include "control/wire_model.hpp"

// The safety controller of the paper's Sec. IV (docs/architecture.md section 4): evasion by virtual
// impedance, task release, prioritised CLIK, recovery, reference limiting and the safety overrides, one
// cycle at a time.
namespace cellguard::control {

// Which rows of the TCP Jacobian (vx vy vz wx wy wz) form a task.
using TaskRows = std::array<bool, 6>;

struct ControllerParams {
  double period_s = 0.004;  // control period (250 Hz)

  // Evasion (14)-(16): diagonal virtual mass and damping per joint. M/D = 0.1 s; at CDF 7.5-13.6 the
  // evasion reaches 0.1-0.8 rad/s and moves the TCP 0.06-0.5 m in a second, inside the IRB 140's limits
  // (the wrist joints carry lighter links: a tenth of the mass and damping).
  JointVector mass = (JointVector() << 2.0, 2.0, 2.0, 0.2, 0.2, 0.2).finished();
  JointVector damping = (JointVector() << 20.0, 20.0, 20.0, 2.0, 2.0, 2.0).finished();

  // Where evasion may take the arm (see EvasionBounds): margin from the joint limits, and the largest
  // offset of each joint from the configuration the task had when it was last fully held.
  double evasion_joint_margin = 0.1;                            // rad
  JointVector evasion_max_offset = JointVector::Constant(0.6);  // rad

  // Task release (19)(21), thresholds on CDF_n (docs/controller.md derives them for this field's scale).
  // CDF_n falls no faster than exp(-t / cdf_release_s) (rises count at once); 0: the raw CDF_n.
  double cdf_release_s = 0.3;
  // Leaving a level needs hysteresis: on its way down CDF_n stays at its value until the measured one is
  // this fraction below it (a backlash), so that a level is left only once CDF_n has fallen that far below
  // the level's boundary. Rises count at once. 0: no hysteresis.
  double level_hysteresis = 0.1;
  // Defaults: config/thresholds/derived.yaml (the paper's values, on its field's scale: paper.yaml).
  double delta_th = 11.81;
  double epsilon = 0.096;
  double delta_th_f = 8.475;
  double epsilon_f = 0.109;

  // Prioritised CLIK (20)(22).
  TaskRows high_rows{true, true, true, false, false, false};  // tool position
  TaskRows low_rows{false, false, false, true, true, true};   // tool orientation
  double k_high = 1.0;                                        // 1/s
  double k_low = 10.0;                                        // 1/s
  double damping_lambda = 0.05;      // damped least squares, largest damping near singularities
  double singular_threshold = 0.05;  // smallest singular value below which damping is applied

  // Recovery phase and the approach from the start-up pose.
  MotionLimits recovery;
  // When m returns to 1, the recovery waits (the arm held where it is, phase still suspended) while its
  // own motion would raise the danger field at a counted point to delta_th: the tool moving back towards
  // x_d,s at the recovery speed would release the task again at once (a lunge towards the person). Off
  // built in, so that logs recorded without the key replay as they ran; on in the shipped files.
  bool recovery_wait = false;

  // Reference limiting: the URDF's position and velocity limits, and these accelerations (rad/s^2).
  JointVector max_acceleration = JointVector::Constant(10.0);
  double velocity_scale = 1.0;    // fraction of the URDF velocity limits the reference may use
  double position_margin = 0.01;  // rad kept from the URDF position limits

  // Start-up: nothing moves before this many cycles in a row with a fresh, fault-free sensor frame.
  int ready_frames = 5;

  // Safety overrides.
  double sensor_stale_s = 0.008;  // 2 sensor periods
  double robot_stale_s = 0.008;   // hold the reference when the robot state is older
  int max_consecutive_overruns = 3;
  double stop_clear_s = 1.0;  // a cleared cause must stay clear this long before resuming

  // What the spots cannot see: robot point speeds near a counted person (safety.presence_limit).
  PresenceLimitParams presence;
};

// An immutable configuration snapshot: swapped as a whole at a cycle boundary.
struct ControllerConfig {
  CellModel cell;
  ControllerParams params;
  TaskTrajectory task;
};

// The constants of a cycle that follow from the configuration alone (the model of the model/data split):
// built once per configuration snapshot, read by every cycle, never written by one.
struct ControllerModel {
  ReferenceLimits limits;           // the reference limiter's bounds (position margin, velocity scale)
  EvasionBounds evasion;            // where evasion may take the arm, inside `limits`
  ClikParams clik;                  // the CLIK's gains and damping; its corrections at the recovery speeds
  double cdf_release_decay = 0.0;   // per cycle, of the held CDF_n (cdf_release_s); 0: the raw CDF_n
  DetectionWindows detection;       // the reading lag and kCoverWindow in cycles
  int presence_confirm_cycles = 1;  // cycles in a row a person must be counted within reach (confirm_s)
  double task_ramp_s = 0.0;         // how long the task's clock takes from 0 to 1 after a recovery
};

ControllerModel make_controller_model(const ControllerConfig& config) noexcept;

// Everything the controller carries from one cycle to the next. A value type: copying it (or logging
// it) captures the controller completely.
struct ControllerState {
  bool initialised = false;
  JointVector q_ref = JointVector::Zero();
  JointVector qd_ref = JointVector::Zero();
  JointVector qd_evasion = JointVector::Zero();  // admittance filter state (16)
  TaskPhase phase = TaskPhase::kApproach;
  double task_time_s = 0.0;
  double task_rate = 0.0;   // how fast the task clock runs (0..1): ramps up when the task restarts
  TaskPose suspended_at;    // x_d,s
  TaskPose held_reference;  // the reference held while suspended (x_d,s when suspended while running)
  PoseMove recovery_move;
  double recovery_time_s = 0.0;
  bool recovery_planned = false;  // recovery_move leads from the current x_d,r to x_d,s
  OverrideReason stop_reason = OverrideReason::kNone;
  int stop_spot = -1;
  double cdf_n_held = 0.0;           // CDF_n after the release hold (see ControllerParams::cdf_release_s)
  double stop_clear_since_s = -1.0;  // time the stop's causes were last seen clear, -1: not clear
  int ready_cycles = 0;              // start-up: cycles in a row with usable sensing (see ready_frames)
  bool sensing_ready = false;        // start-up done; a later "not ready" is a fault like any other
  JointVector q_task = JointVector::Zero();  // the anchor of the evasion bound (see EvasionBounds)
  SpotMemory spot_memory;                    // the detection's per-spot memory
  // The presence limit: when a person was last counted within reach (valid while presence_seen).
  int presence_streak = 0;  // cycles in a row with a person counted within reach
  bool presence_seen = false;
  double presence_seen_s = 0.0;
  // The share of the last rate that the presence limit withheld: the danger field adds it to the measured
  // speed, so that the limit never lowers the level of a person the spots see.
  JointVector presence_withheld = JointVector::Zero();
};

// The data of the model/data split: the constants derived from the last configuration (ControllerModel),
// and work buffers sized once, overwritten every cycle, with no meaning across cycles. step() is a pure
// function of (config, input, state): the same arguments give bit-identical results.
class SafetyController {
 public:
  SafetyController() = default;

  // Starts bumpless at the measured pose: q_ref = q, at rest, phase kWaiting until the sensing is ready.
  static void reset(ControllerState& state, const JointVector& q_measured) noexcept;

  // One control cycle. Does not allocate, throw or touch anything outside its arguments and buffers. The
  // constants derived from `config` are rebuilt when it is another object than the last step's: a
  // configuration is an immutable snapshot, replaced as a whole, never changed in place.
  void step(const ControllerConfig& config, const CycleInput& input, ControllerState& state,
            CycleOutput& output) noexcept;

 private:
  struct ReleaseFactors {
    double m = 1.0;  // position task (19)
    double f = 1.0;  // orientation task (21)
  };
  struct ChosenReference {
    TaskReference reference;  // x_d and its rate, fed to the CLIK
    // How far the task's and the recovery's clocks ran this cycle, so that they can follow the presence
    // limit's factor once it is known.
    double task_clock_step = 0.0;
    double recovery_clock_step = 0.0;
  };

  // The phases of step(), in the paper's order. False: the cycle is answered (a hold) already.
  // Continues from the link's reference when it sent its own (CycleInput::link_reference); resets at the
  // measured pose on the first cycle.
  bool start_bumpless(const CycleInput& input, ControllerState& state, CycleOutput& output) noexcept;
  // 1.-3. Kinematics at the measured state, the detected points and CDF_n; true when the readings are usable.
  bool sense(const ControllerConfig& config, const CycleInput& input, bool joints_finite,
             ControllerState& state, CycleOutput& output) noexcept;
  // 4. The evasion rate (14)-(16), bounded.
  JointVector evade(const ControllerConfig& config, bool readings_usable, const ControllerState& state,
                    CycleOutput& output) noexcept;
  // 5. (first half) m and f on the held CDF_n.
  ReleaseFactors release_task(const ControllerConfig& config, ControllerState& state,
                              CycleOutput& output) noexcept;
  // 8. The safety overrides; true when one answers the cycle (waiting, stale robot state, protective stop).
  bool answered_by_override(const ControllerConfig& config, const CycleInput& input, bool joints_finite,
                            ControllerState& state, CycleOutput& output) noexcept;
  // 6. Suspension and recovery: the reference fed to the CLIK.
  ChosenReference choose_reference(const ControllerConfig& config, const CycleInput& input,
                                   const TaskPose& commanded, const ReleaseFactors& release,
                                   ControllerState& state, CycleOutput& output) noexcept;
  // 5. (second half) and 7. The prioritised CLIK, the presence limit and the reference limiter.
  void form_command(const ControllerConfig& config, const CycleInput& input, const JointVector& qd_evasion,
                    const ReleaseFactors& release, const TaskPose& commanded, const ChosenReference& chosen,
                    ControllerState& state, CycleOutput& output) noexcept;

  // True when the first rate of a recovery from `from` back to `to` would give, at one of this cycle's
  // counted points, a danger field that releases the position task below `m` again.
  bool recovery_would_release(const ControllerConfig& config, const JointVector& q, const Vector3& from,
                              const Vector3& to, double m) noexcept;

  KinematicsData measured_;   // at the measured q, qd: danger field and evasion Jacobians
  KinematicsData commanded_;  // at q_ref: the CLIK loop
  WireSegments segments_;
  KinematicsData predicted_;  // at the measured q with the rate a recovery would start with
  WireSegments predicted_segments_;
  DampedInverse recovery_inverse_;  // of the TCP's position rows, for that rate
  DetectionResult detection_;
  PrioritizedClik clik_;
  ControllerModel model_;                           // of model_source_
  const ControllerConfig* model_source_ = nullptr;  // the snapshot model_ was built from
};

}  // namespace cellguard::control
