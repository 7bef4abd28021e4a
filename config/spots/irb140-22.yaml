# Spot table of the simulated cell (config/cellguard.yaml): the 20 spots of irb140-20.yaml (same ids,
# links, poses and channels) and 21 and 22, the mirror images of 18 (link_5) and 20 (link_6) across their
# link's x-z plane, on DAQ channels 20 and 21, so that the wrist looks to both sides.
# The 20-spot table looks at the wrist's -y side only. In a cell mirrored across the robot's x-z plane
# (tools/behaviour-table --mirror) it misses the arms of two-workers beside the wrist: seeds 2 and 3 of
# 1-10 touch, 8 and 10 come within 3 mm.
# With this table and detection.fold_back_range: 0.6 every shipped scenario, as it is and mirrored (seeds
# 1-10), is seen 99.9-100 % of the time closer than 0.15 m, and nothing touches.
# The cost: in two-workers the wrist spots see the reach into the screw box as a minimum range, and the
# robot holds a protective stop while the arm is there. Figures: docs/sensing.md, "Fold-back suspicion".
# Format and frames as in irb140-20.yaml.
format: cellguard-spots/1
spots:
  - {id: 1, link: link_1, xyz: [0.02, 0.13, 0.12], direction: [0, 1, 0], channel: 0, calibration: nominal}
  - {id: 2, link: link_1, xyz: [0.02, -0.13, 0.12], direction: [0, -1, 0], channel: 1, calibration: nominal}
  - {id: 3, link: link_2, xyz: [0.08, 0, 0.12], direction: [1, 0, 0], channel: 2, calibration: nominal}
  - {id: 4, link: link_2, xyz: [-0.08, 0, 0.12], direction: [-1, 0, 0], channel: 3, calibration: nominal}
  - {id: 5, link: link_2, xyz: [0.057, 0.057, 0.306], direction: [0.541, 0.541, 0.644], channel: 4, calibration: nominal}
  - {id: 6, link: link_2, xyz: [0.057, -0.057, 0.306], direction: [0.541, -0.541, 0.644], channel: 5, calibration: nominal}
  - {id: 7, link: link_2, xyz: [0.08, 0, 0.26], direction: [1, 0, 0], channel: 6, calibration: nominal}
  - {id: 8, link: link_2, xyz: [-0.08, 0, 0.26], direction: [-1, 0, 0], channel: 7, calibration: nominal}
  - {id: 9, link: link_3, xyz: [0.121, 0.06, 0.06], direction: [0.644, 0.541, 0.541], channel: 8, calibration: nominal}
  - {id: 10, link: link_3, xyz: [0.121, -0.06, 0.06], direction: [0.644, -0.541, 0.541], channel: 9, calibration: nominal}
  - {id: 11, link: link_3, xyz: [0.121, 0.085, 0], direction: [0.644, 0.765, 0], channel: 10, calibration: nominal}
  - {id: 12, link: link_3, xyz: [0.121, -0.085, 0], direction: [0.644, -0.765, 0], channel: 11, calibration: nominal}
  - {id: 13, link: link_4, xyz: [-0.04, 0.042, 0.042], direction: [0.644, 0.541, 0.541], channel: 12, calibration: nominal}
  - {id: 14, link: link_4, xyz: [-0.04, -0.042, 0.042], direction: [0.644, -0.541, 0.541], channel: 13, calibration: nominal}
  - {id: 15, link: link_4, xyz: [-0.11, 0.042, 0.042], direction: [0.644, 0.541, 0.541], channel: 14, calibration: nominal}
  - {id: 16, link: link_4, xyz: [-0.11, -0.042, 0.042], direction: [0.644, -0.541, 0.541], channel: 15, calibration: nominal}
  - {id: 17, link: link_5, xyz: [0, 0, 0.065], direction: [0, 0, 1], channel: 16, calibration: nominal}
  - {id: 18, link: link_5, xyz: [0, -0.046, 0.046], direction: [0, -0.707, 0.707], channel: 17, calibration: nominal}
  - {id: 19, link: link_6, xyz: [-0.017, 0, 0.045], direction: [0.644, 0, 0.765], channel: 18, calibration: nominal}
  - {id: 20, link: link_6, xyz: [-0.017, -0.032, 0.032], direction: [0.644, -0.541, 0.541], channel: 19, calibration: nominal}
  - {id: 21, link: link_5, xyz: [0, 0.046, 0.046], direction: [0, 0.707, 0.707], channel: 20, calibration: nominal}
  - {id: 22, link: link_6, xyz: [-0.017, 0.032, 0.032], direction: [0.644, 0.541, 0.541], channel: 21, calibration: nominal}
