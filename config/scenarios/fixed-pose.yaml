# Paper, Sec. VI-A, first experiment: the tool holds a fixed pose while a person carrying a card board walks
# up to the robot from the side and from the front, stops at medium and at close range, and leaves.
# Format: docs/simcell.md. Units: m, s, rad. The robot's base is at the origin, x forward, z up; the known
# tables of config/cellguard.yaml stand at x 0.3-0.8 on both sides of the x axis.
format: cellguard-scenario/1
name: fixed-pose
description: one person with a card board approaching a robot that holds its tool still
duration: 60.0

people:
  - name: operator
    height: 1.75
    start: 2.0
    speed: 0.8
    facing: robot                  # keeps the board towards the robot while walking around it
    board: {size: [0.01, 0.60, 0.80], centre: [0.40, 0.0, 0.95]}
    path:
      - {xy: [0.0, 2.6]}                           # outside the cell, left of the robot
      - {xy: [0.0, 1.05], pause: 5.0}              # board about 0.5 m from the arm
      - {xy: [0.0, 0.80], speed: 0.3, pause: 3.0}  # about 0.25 m: close
      - {xy: [0.0, 1.60], pause: 2.0}              # back off
      - {xy: [1.70, 1.20]}                         # round the box table
      - {xy: [1.50, 0.0], pause: 4.0}              # in front of the tool: about 0.5 m
      - {xy: [1.22, 0.0], speed: 0.3, pause: 3.0}  # about 0.25 m
      - {xy: [2.60, 0.40]}                         # leave
      - {xy: [2.60, 2.60]}

# The tool held in front of the robot, tilted 0.4 rad forward from pointing straight down (q5 about 1.3 rad,
# well away from the wrist singularity q5 = 0), where the board comes close both from the left and the front.
task:
  kind: fixed-pose
  waypoints:
    - {position: [0.55, 0.0, 0.60], rpy: [0.0, 2.7416, 0.0]}
