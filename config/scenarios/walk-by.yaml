# Walk-by: a worker walks briskly (1.6 m/s) straight past the front of the robot, three times, while the tool
# follows the linear path of linear-path.yaml. The worker never stops and never reaches in: the line of the
# walk (x = 0.88 m, just in front of the tables' front edges) passes within about 0.17 m of the robot,
# closer than 0.25 m for about 0.3 s per pass. Tests that a fast, brief and harmless pass is seen in time
# (medium or above while the separation is below 0.25 m) and that the task carries on right after it (no
# latched stop, little lost progress).
# Format: docs/simcell.md. Units: m, s, rad. The robot's base is at the origin, x forward, z up; the known
# tables of config/cellguard.yaml stand at x 0.3-0.8 on both sides of the x axis.
format: cellguard-scenario/1
name: walk-by
description: a worker walking past the front of the robot at 1.6 m/s, three times, during the linear path
duration: 60.0

people:
  - name: passer-by
    height: 1.75
    start: 3.0
    speed: 1.6
    facing: path                    # looks where they walk: one arm swings past on the robot's side
    path:
      - {xy: [0.88, -2.60]}           # right of the robot, outside the cell
      - {xy: [0.88, 2.60], pause: 13.0}   # past the front of both tables (3.25 s a pass)
      - {xy: [0.88, -2.60], pause: 13.0}  # and back
      - {xy: [0.88, 2.60]}                # a third time, then stays outside on the left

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
