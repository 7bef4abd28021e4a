# cellguard configuration of the real cell PC: the ABB IRB 140 with its IRC5 controller and the 20 Sharp
# spots on an NI PCI-6071E (Comedi, /dev/comedi0). The robot and calibration files are the same as for the
# simulated cell (relative paths: installed, this file lives in /etc/cellguard next to them). The spot table
# is the 20-spot one, as wired. The simulated cell's default, spots/irb140-22.yaml, adds two wrist spots on
# DAQ channels 20 and 21: mount and wire them, then name that table here and list channels 0-21.
# Use it as the service's configuration: cp /etc/cellguard/cell-pc.yaml /etc/cellguard/cellguard.yaml
# Units are SI (m, s, rad).

robot:
  urdf: robots/irb140.urdf
  tool_frame: tool0
  tcp:
    xyz: [0.0, 0.0, 0.10]
    rpy: [0.0, 0.0, 0.0]
  tool_radius: 0.02  # the tool as a capsule from tool0 to the TCP (m): measure the cell's own tool

danger_field:
  wire_frames: [base_link, link_1, link_2, link_3, link_4, link_5, link_6, tcp]
  skip_coincident: true
  default_radius: 0.05
  static_gain: 1.0
  kinetic_gain: 1.0

detection:
  d_min: 0.20
  self_margin: 0.03
  obstacle_tolerance: 0.01
  fold_back_range: 0.60        # m: after a person at d_min, that spot's readings up to this range count at d_min
                               # until ruled out (docs/sensing.md, "Fold-back suspicion"); 0: off
  covered_hold: true           # a hand on a spot reads like an empty beam: docs/sensing.md, "Covered spots"

spots: spots/irb140-20.yaml

# Known obstacles of the cell (measure them in the robot's base frame).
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

daemon:
  # The real-time threads share CPU 1, which the kernel keeps free of other work (boot with isolcpus=1
  # nohz_full=1, and move IRQs off it); the recorder and the supervisor stay on CPU 0.
  threads:
    link:     {priority: 80, cpu: 1, stack_size: 256KiB}
    control:  {priority: 75, cpu: 1, stack_size: 256KiB}
    sensor:   {priority: 70, cpu: 1, stack_size: 256KiB}
    recorder: {cpu: 0}
  allow_degraded: false        # without SCHED_FIFO and mlockall the daemon refuses to start
  # The robot's task: a file with a task: section (the scenarios' format: only task: is read from it).
  # Write the cell's own task file and name it here; --scenario on the command line overrides it.
  task: scenarios/pick-and-place.yaml
  lock_memory: true
  link:
    protocol: orca
    # The IRC5 answers on its service port at 192.168.125.1 and hands the PC an address of that network by
    # DHCP: listen on every address and read datagrams only from the controller.
    bind_address: 0.0.0.0
    bind_port: 6510
    peer_address: 192.168.125.1
    peer_port: 0               # the controller may send from an ephemeral port
    period: 0.004
    comm_timeout: 0.020        # 5 periods
    max_bad_in_a_row: 3
    max_late_answers: 3
  daq:
    source: comedi
    device: /dev/comedi0
    subdevice: 0               # analog input of the PCI-6071E
    channels: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
    reference: rse             # single-ended against the board's ground (64 inputs; diff: 32), docs/daq.md
    range: [0.0, 3.0]          # volts to cover: picks the board's 0..5 V range
    sample_period: 0.004       # hardware-timed scans, 250 Hz
    lost_after: 0.5            # s without a scan: DAQ lost (latched fault, watchdog no longer fed)
  control_socket:
    path: /run/cellguard/cellguard.sock
    mode: "0660"
  recorder:
    folder: /var/log/cellguard # the unit's LogsDirectory=
    max_file_size: 256MiB
    files_kept: 40
    ring_capacity: 16384
    compression: zstd          # about 3.5x smaller: 40 files of 256 MiB keep about a day (docs/commissioning.md)
  watchdog:
    enabled: true

# Safety controller: the built-in defaults (the paper's Sec. VI) but for the task-release thresholds, which
# are derived for this project's danger field (docs/controller.md); config/cellguard.yaml lists every key.
controller:
  thresholds: thresholds/derived.yaml   # paper's values: thresholds/paper.yaml
  recovery_wait: true   # a recovery waits while its way back would release the task again (no lunge)

# What the spots cannot see (docs/safety-case.md): while a person has been counted within `reach` of the
# robot in the last `hold` seconds (a count that held `confirm` seconds), every robot point's speed stays
# below the lowest ISO/TS 15066 transient contact speed of the body regions that can be at its height
# (people of `stature` standing on the floor at `floor_height` in the base frame; robot mass
# m_R = moving_mass/2 + payload, the IRB 140's datasheet).
safety:
  presence_limit: {enabled: true, reach: 1.0, hold: 2.0, confirm: 0.02, moving_mass: 98.0, payload: 6.0,
                   stature: [1.50, 1.95], floor_height: 0.0}
