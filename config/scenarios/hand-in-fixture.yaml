# Hand in a fixture: a worker at the pick table's front edge puts a hand deep into the screw support (a
# known obstacle of the cell, config/cellguard.yaml) and keeps it there for 5 s, twice, while the robot comes
# down onto the support to take a screw (the task of pick-and-place.yaml). Like worker-support of
# pick-and-place.yaml, but the reaches last more than twice as long and go 5 cm into the support's volume
# instead of stopping on its top, so the hand and forearm sit where the spots see the fixture: points on
# the hand lie on or inside the known obstacle. Tests that a person is not taken for the fixture they are
# touching (the danger level must rise while the tool comes down within about 0.15 m of the hand).
# Format: docs/simcell.md. Units: m, s, rad. The robot's base is at the origin, x forward, z up; the tables
# and what stands on them (screw_box, screw_support) are the known obstacles of config/cellguard.yaml.
format: cellguard-scenario/1
name: hand-in-fixture
description: a worker keeping a hand deep in the screw support for 5 s, twice, while the robot picks there
duration: 60.0

people:
  - name: worker-support
    height: 1.80
    start: 9.0
    speed: 1.0
    facing: robot
    path:
      - {xy: [2.20, -2.20]}
      - {xy: [0.62, -0.86], pause: 8.0}    # at the pick table's front edge, 11 s to 19 s
      - {xy: [2.20, -2.20], pause: 16.0}
      - {xy: [0.58, -0.86], pause: 10.0}   # back again, 39 s to 49 s
      - {xy: [2.20, -2.20]}
    reach:                                 # the support spans x 0.54-0.66, y -0.44..-0.36, z 0.25-0.35
      - {arm: left, start: 13.0, end: 18.0, ramp: 0.8, target: [0.60, -0.41, 0.30]}
      - {arm: left, start: 43.5, end: 48.5, ramp: 0.8, target: [0.60, -0.41, 0.30]}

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
