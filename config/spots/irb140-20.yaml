# Example spot table: 20 Sharp GP2Y0A02YK0F spots on an ABB IRB 140, in the link frames of
# config/robots/irb140.urdf. xyz: spot position on the link's surface (m); direction: measuring axis
# (the spot frame's z). channel: DAQ analog input. calibration: 'nominal' or a table file (relative to
# this file). The simulated cell's sensors follow the nominal curve, so every spot here uses it; on the
# real cell, point each spot at its own table (e.g. calibration: ../calibration/spot-07.yaml, made by
# `cellguard calibrate`).
# Placement: ids 1-4, 7 and 8 look out horizontally from the base and the upper arm (people walking by);
# the others sit on the upper arm, the forearm, the wrist and the flange, tilted 40 degrees towards the
# tool, where people reach in: a greedy selection from rings of candidates around every link (8 directions,
# 3 tilts) by how often their beams meet a person in the close approaches (< 0.25 m) of the shipped
# scenarios, mirrored for symmetry (but for the wrist: 17-20 look up and to the -y side only;
# irb140-22.yaml adds the mirror images of 18 and 20). The 20 spots of the first table looked at the tables and the floor
# around the tool and saw none of the hands reaching in.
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
