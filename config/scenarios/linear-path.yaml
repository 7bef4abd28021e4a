# Paper, Sec. VI-A, second experiment: the tool follows a linear path while a person carrying a card board
# moves around the robot, coming close on the left, in front and on the right.
# Format: docs/simcell.md. Units: m, s, rad. The robot's base is at the origin, x forward, z up; the known
# tables of config/cellguard.yaml stand at x 0.3-0.8 on both sides of the x axis.
format: cellguard-scenario/1
name: linear-path
description: one person with a card board walking round a robot that moves its tool along a line
duration: 70.0

people:
  - name: operator
    height: 1.80
    start: 1.0
    speed: 1.0
    facing: robot
    board: {size: [0.01, 0.70, 0.70], centre: [0.38, 0.0, 1.00]}
    path:
      - {xy: [-1.80, 1.80]}                         # behind the robot, left
      - {xy: [-0.30, 1.10], pause: 3.0}             # left of the base: about 0.6 m
      - {xy: [-0.10, 0.85], speed: 0.4, pause: 4.0}  # about 0.3 m
      - {xy: [0.0, 1.30], pause: 1.0}
      - {xy: [1.40, 1.10], speed: 1.2}              # round the box table
      - {xy: [1.35, 0.05], pause: 4.0}              # in front: about 0.4 m
      - {xy: [1.20, -0.05], speed: 0.3, pause: 3.0} # about 0.25 m
      - {xy: [1.40, -1.10], speed: 1.2}             # round the pick table
      - {xy: [0.0, -1.05], pause: 4.0}              # right of the base: about 0.5 m
      - {xy: [-0.15, -0.82], speed: 0.3, pause: 3.0} # about 0.3 m
      - {xy: [-1.80, -1.80]}                        # leave behind the robot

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
