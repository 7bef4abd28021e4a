# Paper, Sec. VI-B: the robot picks screws from a support on one table and drops them into a box on the
# other. A first worker comes to the box table to take a screw from the box while the robot is on its way
# there; later a second worker comes from the other side to put new screws into the support.
# Format: docs/simcell.md. Units: m, s, rad. The robot's base is at the origin, x forward, z up; the tables
# themselves are the known obstacles of config/cellguard.yaml (box_table on the left, pick_table on the
# right); the screw box and the support on them are known obstacles there too.
format: cellguard-scenario/1
name: pick-and-place
description: two workers reaching into the workspace from different sides during a pick-and-place cycle
duration: 60.0

people:
  - name: worker-box                 # takes a screw from the box (Fig. 14 c-e)
    height: 1.70
    start: 6.0
    speed: 1.1
    path:
      - {xy: [0.45, 2.60]}
      - {xy: [0.45, 0.82], pause: 7.0}   # at the box table's far edge
      - {xy: [0.45, 2.60]}
    facing: robot
    reach:
      - {arm: right, start: 9.0, end: 12.5, target: [0.50, 0.45, 0.40]}   # into the box

  - name: worker-support             # puts screws into the support (Fig. 14 f-h)
    height: 1.85
    start: 24.0
    speed: 1.0
    path:
      - {xy: [2.20, -2.20]}
      - {xy: [0.62, -0.86], pause: 8.0}  # at the pick table's front edge
      - {xy: [2.20, -2.20]}
    facing: robot
    reach:
      - {arm: left, start: 27.0, end: 29.0, target: [0.60, -0.40, 0.35]}  # into the support
      - {arm: left, start: 30.0, end: 32.0, target: [0.64, -0.40, 0.35]}

objects: []                          # the screw box and the support are known obstacles of the cell
                                     # (config/cellguard.yaml), so the simulator places them from there

faults: []                           # none: the experiment ran with healthy sensors

# The cycle takes two screws in turn (x 0.57 and 0.63 of the support) and drops each into the box: down onto
# the support from 0.15 m above it, up, across the front of the robot to 0.10 m above the box, down, up. The
# tool points down, tilted 0.4 rad outwards (yaw towards the table) to keep the wrist well inside the reach
# over the far pick table. One cycle is about 31 s: the robot is on its way to the box while worker-box
# reaches in (9-12.5 s) and back at the support while worker-support does (27-32 s).
task:
  kind: waypoints
  cyclic: true
  limits: {linear_speed: 0.25, linear_accel: 0.5, angular_speed: 0.5, angular_accel: 1.0}
  waypoints:
    - {position: [0.57, -0.40, 0.55], rpy: [0.0, 2.7416, -0.59]}              # above the first screw
    - {position: [0.57, -0.40, 0.40], rpy: [0.0, 2.7416, -0.59], dwell: 0.5}  # take it
    - {position: [0.57, -0.40, 0.55], rpy: [0.0, 2.7416, -0.59]}
    - {position: [0.50, 0.45, 0.60], rpy: [0.0, 2.7416, 0.73]}                # above the box
    - {position: [0.50, 0.45, 0.50], rpy: [0.0, 2.7416, 0.73], dwell: 0.3}    # drop it
    - {position: [0.50, 0.45, 0.60], rpy: [0.0, 2.7416, 0.73]}
    - {position: [0.63, -0.40, 0.55], rpy: [0.0, 2.7416, -0.59]}              # above the second screw
    - {position: [0.63, -0.40, 0.40], rpy: [0.0, 2.7416, -0.59], dwell: 0.5}
    - {position: [0.63, -0.40, 0.55], rpy: [0.0, 2.7416, -0.59]}
    - {position: [0.50, 0.45, 0.60], rpy: [0.0, 2.7416, 0.73]}
    - {position: [0.50, 0.45, 0.50], rpy: [0.0, 2.7416, 0.73], dwell: 0.3}
    - {position: [0.50, 0.45, 0.60], rpy: [0.0, 2.7416, 0.73]}
