# Two workers at once: both stand at the tables for over 20 s at the same time, one on the left at the box
# table's far edge, one on the right at the pick table's front edge, while the tool follows the linear path
# of linear-path.yaml from one table to the other. Each reaches twice, the reaches overlapping in time:
# first down into the box and into the screw support, then up towards the line the tool follows (about
# 0.12 m on the left and 0.2 m on the right from the robot at its closest). Tests that two people on
# opposite sides are both seen, that evading one does not drive the robot into the other, and that the task
# goes on once both are gone.
# Format: docs/simcell.md. Units: m, s, rad. The robot's base is at the origin, x forward, z up; the known
# tables of config/cellguard.yaml stand at x 0.3-0.8 on both sides of the x axis.
format: cellguard-scenario/1
name: two-workers
description: two workers at the tables on opposite sides at the same time, reaching in, during the linear path
duration: 60.0

people:
  - name: worker-left
    height: 1.70
    start: 4.0
    speed: 1.2
    facing: robot
    path:
      - {xy: [0.45, 2.60]}
      - {xy: [0.45, 0.84], pause: 22.0}   # at the box table's far edge from 5.5 s to 27.5 s
      - {xy: [0.45, 2.60]}
    reach:
      - {arm: right, start: 8.0, end: 14.0, target: [0.50, 0.45, 0.40]}    # into the screw box
      - {arm: right, start: 17.0, end: 25.0, target: [0.45, 0.50, 0.62]}   # up towards the tool's path
  - name: worker-right
    height: 1.85
    start: 4.0
    speed: 1.1
    facing: robot
    path:
      - {xy: [2.20, -2.20]}
      - {xy: [0.62, -0.88], pause: 23.0}  # at the pick table's front edge from 5.9 s to 28.9 s
      - {xy: [2.20, -2.20]}
    reach:
      - {arm: left, start: 9.0, end: 15.0, target: [0.60, -0.40, 0.45]}    # above the screw support
      - {arm: left, start: 20.0, end: 27.0, target: [0.55, -0.48, 0.60]}   # up towards the tool's path

objects: []
faults: []

# The tool goes back and forth along a line across the front of the robot, 0.25-0.30 m above the tables, from
# above the pick table (right) to above the box table (left). It points down, tilted 0.4 rad outwards, so
# the orientation turns with the path (yaw -0.66 to 0.66 rad).
task:
  kind: linear-path
  cyclic: true                     # back to the first end and again
  limits: {linear_speed: 0.25, linear_accel: 0.5, angular_speed: 0.5, angular_accel: 1.0}
  waypoints:
    - {position: [0.45, -0.35, 0.55], rpy: [0.0, 2.7416, -0.661], dwell: 1.0}
    - {position: [0.45, 0.35, 0.55], rpy: [0.0, 2.7416, 0.661], dwell: 1.0}
