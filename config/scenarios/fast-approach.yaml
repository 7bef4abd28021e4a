# Fast approach: a worker hurries up to the front of the robot at 2.0 m/s (the upper end of walking speeds)
# and reaches with one hand towards the tool's path for 7 s while the robot carries screws across its front
# (the task of pick-and-place.yaml), twice: from the front right, then from the front left. The walk in
# takes under a second, so the danger level has to rise while the worker is still coming; the hand stops
# about 0.15 m in front of and 0.13 m above the line the tool follows, so the tool passes within about
# 0.1-0.15 m of it if the robot does not give way. Tests the reaction to a fast approach and to a hand near
# the tool, and that the cycle resumes once the worker is gone.
# Format: docs/simcell.md. Units: m, s, rad. The robot's base is at the origin, x forward, z up; the tables
# and what stands on them are the known obstacles of config/cellguard.yaml.
format: cellguard-scenario/1
name: fast-approach
description: a worker hurrying up at 2 m/s and reaching towards the tool, twice, during pick-and-place
duration: 60.0

people:
  - name: hasty-worker
    height: 1.80
    start: 19.0
    speed: 2.0
    facing: robot
    path:
      - {xy: [2.60, -0.60]}             # outside the cell, front right
      - {xy: [1.05, -0.05], pause: 8.0}  # in front of the robot, 0.8 s later
      - {xy: [2.60, 0.60], pause: 13.0}  # back out, front left
      - {xy: [1.05, 0.05], pause: 8.0}   # in again
      - {xy: [2.60, -0.60]}
    reach:                               # towards the tool's path across the front (y 0, z 0.57)
      - {arm: right, start: 20.0, end: 27.0, ramp: 0.4, target: [0.72, -0.02, 0.70]}
      - {arm: left, start: 43.0, end: 50.0, ramp: 0.4, target: [0.72, 0.02, 0.70]}

objects: []
faults: []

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
