# cellguard configuration: the simulated cell with an ABB IRB 140 and the 22-spot example table.
# Units are SI (m, s, rad). Relative paths are relative to this file.

robot:
  urdf: robots/irb140.urdf
  tool_frame: tool0            # URDF link fixed to the flange
  tcp:                         # tool centre point relative to tool_frame (tool0: z along the flange axis)
    xyz: [0.0, 0.0, 0.10]
    rpy: [0.0, 0.0, 0.0]
  tool_radius: 0.02             # the tool (the screw gripper) as a capsule from tool0 to the TCP, m;
                               # 0: no tool geometry. Spots expect to see it; separations include it

danger_field:
  # Wire model (paper eq. 3-5): segments between consecutive frame origins from the base to the tool.
  wire_frames: [base_link, link_1, link_2, link_3, link_4, link_5, link_6, tcp]
  skip_coincident: true        # drop link_5 (same origin as link_4 on the IRB 140) and other coincident pairs
  default_radius: 0.05         # clamp radius for links without collision geometry
  static_gain: 1.0             # paper's unit constants: SDF = 1/d
  kinetic_gain: 1.0            #                         KDF = |v| (1 + cos) / d^2

detection:
  d_min: 0.20                  # readings below this (and fold-back readings) count at d_min unless the cell
                               # model expects the robot or a fixture there
  max_range: 0.80              # beyond it a reading is "nothing in range" (the paper used 20-80 cm)
  mode: model                  # model: each beam cast against the robot and the obstacles (docs/sensing.md);
                               # paper: the paper's point filter (self_margin, obstacle_tolerance)
  k_sigma: 3.0                 # a reading within k_sigma * sqrt(sigma^2 + model_sigma^2) of the expected range
  model_sigma: 0.01            # m: the model's own uncertainty (spot poses, fixture positions)
  reading_lag: 0.060           # s: how old a reading's value can be; the robot or a fixture expected within
                               # d_min during that time still explains a minimum-range reading
  fold_back_range: 0.60        # m (0: off): after a person counted at d_min, that spot's person readings up to
                               # this range count at d_min too (nearer than the curve's peak a body reads
                               # 0.3-0.6 m); docs/sensing.md, "Fold-back suspicion"
  covered_hold: true           # a suspect spot going from a rising 0.30 m or more straight to nothing in range
                               # (robot still) may have a hand on it: it holds the stop while another spot sees a
                               # person within 1 m; docs/sensing.md, "Covered spots"
  beam_half_angle: 0.03        # rad: the cone cast around each spot's axis (beam width, mounting tolerance)
  range_noise_v: 0.005         # V: noise left after the median of three, mapped through the table's slope
  calibration_error: 0.02      # relative error of a spot's calibration table
  self_margin: 0.03            # paper mode: points within this of the robot's capsules are self-detections
  obstacle_tolerance: 0.01     # paper mode: points within this of a known obstacle's hull belong to it

spots: spots/irb140-22.yaml

# Known obstacles as vertex lists; their convex hulls are built at load time.
obstacles:
  - name: floor
    vertices: [[-3, -3, -0.5], [3, -3, -0.5], [3, 3, -0.5], [-3, 3, -0.5],
               [-3, -3, 0.0], [3, -3, 0.0], [3, 3, 0.0], [-3, 3, 0.0]]
  - name: pick_table
    vertices: [[0.40, -0.60, 0.0], [0.80, -0.60, 0.0], [0.80, -0.20, 0.0], [0.40, -0.20, 0.0],
               [0.40, -0.60, 0.25], [0.80, -0.60, 0.25], [0.80, -0.20, 0.25], [0.40, -0.20, 0.25]]
  - name: box_table
    vertices: [[0.30, 0.25, 0.0], [0.70, 0.25, 0.0], [0.70, 0.65, 0.0], [0.30, 0.65, 0.0],
               [0.30, 0.25, 0.30], [0.70, 0.25, 0.30], [0.70, 0.65, 0.30], [0.30, 0.65, 0.30]]
  # What stands on the tables belongs to the cell too: the spots look at it at every pick and drop.
  - name: screw_box            # on box_table
    vertices: [[0.40, 0.375, 0.30], [0.60, 0.375, 0.30], [0.60, 0.525, 0.30], [0.40, 0.525, 0.30],
               [0.40, 0.375, 0.40], [0.60, 0.375, 0.40], [0.60, 0.525, 0.40], [0.40, 0.525, 0.40]]
  - name: screw_support        # on pick_table
    vertices: [[0.54, -0.44, 0.25], [0.66, -0.44, 0.25], [0.66, -0.36, 0.25], [0.54, -0.36, 0.25],
               [0.54, -0.44, 0.35], [0.66, -0.44, 0.35], [0.66, -0.36, 0.35], [0.54, -0.36, 0.35]]

# The daemon (cellguardd). Every key is optional; the values below are the defaults for the simulated cell
# (but for the scenario: without one the cell has no people). config/cell-pc.yaml shows the real cell PC.
daemon:
  threads:                     # SCHED_FIFO priority 1-99, cpu -1 = any, stack_size in bytes (or KiB, MiB)
    # The three share one CPU: a state goes link -> control -> link, and on one CPU each hand-off is a
    # switch between two threads there, where across CPUs it is the wake-up of another (docs/performance.md,
    # "State to command"). CPU 0 is on every machine; config/cell-pc.yaml isolates CPU 1 for them.
    link:     {priority: 80, cpu: 0, stack_size: 256KiB}    # decodes state k first ...
    control:  {priority: 75, cpu: 0, stack_size: 256KiB}    # ... then the cycle answers it
    sensor:   {priority: 70, cpu: 0, stack_size: 256KiB}
    recorder: {cpu: -1}        # an ordinary thread: no priority
  allow_degraded: true         # without real-time privileges, run with ordinary scheduling (default:
                               # true for the simulated and replay sources, false for comedi)
  lock_memory: true            # mlockall before the real-time threads start
  link:
    protocol: orca             # orca (LabComm over UDP) or egm (ABB EGM; default bind_port 6511)
    bind_address: 127.0.0.1    # cellguard sim-controller plays the IRC5 on loopback
    bind_port: 6510
    peer_address: 127.0.0.1    # datagrams from other addresses are dropped
    peer_port: 0               # 0: any source port
    period: 0.004              # s, the controller's clock (250 Hz)
    comm_timeout: 0.020        # s without a state: controlled stop, fault "comm timeout"
    max_bad_in_a_row: 3        # malformed / wrong-session / non-finite datagrams in a row: fault
    max_late_answers: 3        # states in a row the control step left unanswered: controlled stop
    # egm only: speed_filter: 0.008 (s, joint speeds differenced from the EgmRobot positions are filtered
    # with this time constant), send_speed_ref: true (speedRef joints in each EgmSensor)
  daq:
    source: simulated          # comedi, simulated or replay
    channels: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21]  # one per spot (built-in: 0-19)
    sample_period: 0.004       # s (250 Hz)
    lost_after: 0.5            # s without a scan: DAQ lost (latched fault, watchdog no longer fed)
    scenario: scenarios/pick-and-place.yaml   # people and objects of the simulated cell
  control_socket:
    path: /run/cellguard/cellguard.sock
    mode: "0660"               # owner and group cellguard
  recorder:
    # folder: logs            # default: $LOGS_DIRECTORY (systemd), else ./cellguard-logs
    max_file_size: 64MiB       # then the next file starts
    files_kept: 20             # older files are deleted
    ring_capacity: 8192        # records buffered between the control and the recorder thread (2^n)
    compression: zstd          # zstd (blocks of about 0.5 s, docs/log-format.md) or none (plain LabComm)
  watchdog:
    enabled: true              # systemd's watchdog (WatchdogSec=), when the unit sets one
  # Plant interfaces, off by default (docs/plant.md): Prometheus text on http://address:port/metrics, and
  # retained JSON topics <topic_prefix>/{state,danger,stops,link,threads} on an MQTT broker.
  metrics: {enabled: false, address: 127.0.0.1, port: 9467}
  mqtt: {enabled: false, host: 127.0.0.1, port: 1883, topic_prefix: cellguard, client_id: cellguardd, qos: 1}
  # The live view (docs/view.md): the cell in 3-D at http://listen/ and for Foxglove or Lichtblick
  # (ws://listen), read-only, off the real-time threads; on in `cellguard demo`. A non-loopback address
  # shows the cell to everyone who can reach it.
  view: {enabled: false, listen: 127.0.0.1:8765, rate_hz: 25, max_clients: 4}

# Safety controller (paper Sec. IV; values of Sec. VI). Optional: a key left out keeps its built-in default.
controller:
  period: 0.004                # s, control period (250 Hz, the EGM rate)
  # Evasion (14)-(16): diagonal virtual mass and damping, one number for all joints or a list of six.
  mass: [2.0, 2.0, 2.0, 0.2, 0.2, 0.2]      # M/D = 0.1 s: a first-order response per joint
  damping: [20.0, 20.0, 20.0, 2.0, 2.0, 2.0]
  # Where evasion may take the arm: kept this far (rad) from the joint limits, and no farther from the
  # configuration the task had when it was last fully held (rad, per joint or one for all).
  evasion_joint_margin: 0.1
  evasion_max_offset: 0.6
  # Task release on CDF_n (19)(21): the orientation is released between delta_th_f (1 -/+ epsilon_f), the
  # position between delta_th (1 -/+ epsilon); delta_th_f (1 + epsilon_f) must not exceed delta_th (1 - epsilon).
  cdf_release: 0.3            # s: CDF_n falls no faster than exp(-t / 0.3 s); rises count at once
  level_hysteresis: 0.1       # a level is left only once the measured CDF_n is 10 % below the held one
  thresholds: thresholds/derived.yaml   # delta_th, epsilon, delta_th_f, epsilon_f, derived from reference
                                        # situations on this field (docs/controller.md); paper: thresholds/paper.yaml
  # Prioritised CLIK (20)(22): rows of the tool Jacobian by name (x y z rx ry rz) and their gains (1/s).
  high_rows: [x, y, z]         # tool position
  low_rows: [rx, ry, rz]       # tool orientation
  k_high: 1.0
  k_low: 10.0
  damping_lambda: 0.05         # damped least squares near singularities
  singular_threshold: 0.05     # smallest singular value below which damping is applied
  # Return to the suspended reference after an evasion, and the approach from the start-up pose.
  recovery_wait: true                  # wait while the way back would raise the field to release (no lunge)
  recovery: {linear_speed: 0.25, linear_accel: 0.5, angular_speed: 0.5, angular_accel: 1.0}
  # Reference limiting: the URDF's position and velocity limits plus these.
  max_acceleration: 10.0       # rad/s^2, per joint or a list of six
  velocity_scale: 1.0          # fraction of the URDF velocity limits
  position_margin: 0.01        # rad kept from the URDF position limits
  # Safety overrides.
  sensor_stale: 0.008          # s, 2 sensor periods
  robot_stale: 0.008           # s, hold the reference when the robot state is older
  max_consecutive_overruns: 3
  stop_clear: 1.0              # s a cleared cause must stay clear before the robot resumes
  ready_frames: 5              # start-up: nothing moves before this many good sensor frames in a row

# What the spots cannot see (docs/safety-case.md): while a person has been counted within `reach` of the
# robot in the last `hold` seconds (a count that held `confirm` seconds), every robot point's speed stays
# below the lowest ISO/TS 15066 transient contact speed of the body regions that can be at its height
# (people of `stature` standing on the floor at `floor_height` in the base frame; robot mass
# m_R = moving_mass/2 + payload, the IRB 140's datasheet).
safety:
  presence_limit: {enabled: true, reach: 1.0, hold: 2.0, confirm: 0.02, moving_mass: 98.0, payload: 6.0,
                   stature: [1.50, 1.95], floor_height: 0.0}
