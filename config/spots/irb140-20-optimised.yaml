# Made by `cellguard placement optimise --spots 20 --objective coverage
#   --samples 3000 --validation 3000 --seed 1 --out irb140-20-optimised.yaml` (docs/placement.md):
#   20 of 330 candidate nodes of irb140.yaml, maximum coverage solved exactly (CBC).
# Detection probability (at least one spot meets the person): optimisation set 94.3 %,
#   validation set 91.7 % (95 % CI 90.7 % - 92.7 %), gap to the optimum 0.00 %;
#   the configured table irb140-22.yaml on the same sets: 54.1 % / 54.7 %.
# In the closed loop (docs/placement.md, "In the closed loop") it sees people standing next to the robot but
#   misses hands reaching in at the tables: the simulated cell keeps irb140-22.yaml (irb140-20.yaml and the
#   mirror images of its wrist spots 18 and 20), the real cell PC irb140-20.yaml.
format: cellguard-spots/1
spots:
  - {id: 1, link: link_1, xyz: [0.1331, -0.0532, 0.075], direction: [0.9048, -0.4258, 0], channel: 0, calibration: nominal}
  - {id: 2, link: link_1, xyz: [0.1428, -0.0234, 0.075], direction: [0.9823, -0.1874, 0], channel: 1, calibration: nominal}
  - {id: 3, link: link_1, xyz: [0.1389, 0.0386, 0.075], direction: [0.9511, 0.309, 0], channel: 2, calibration: nominal}
  - {id: 4, link: link_1, xyz: [0.1255, 0.067, 0.075], direction: [0.8443, 0.5358, 0], channel: 3, calibration: nominal}
  - {id: 5, link: link_1, xyz: [-0.0111, 0.1211, 0.105], direction: [-0.2487, 0.9686, 0], channel: 4, calibration: nominal}
  - {id: 6, link: link_1, xyz: [0.0043, -0.124, 0.105], direction: [-0.1253, -0.9921, 0], channel: 5, calibration: nominal}
  - {id: 7, link: link_1, xyz: [0.066, -0.1162, 0.105], direction: [0.3681, -0.9298, 0], channel: 6, calibration: nominal}
  - {id: 8, link: link_1, xyz: [0.0935, -0.1011, 0.105], direction: [0.5878, -0.809, 0], channel: 7, calibration: nominal}
  - {id: 9, link: link_1, xyz: [0.0802, 0.1095, 0.105], direction: [0.4818, 0.8763, 0], channel: 8, calibration: nominal}
  - {id: 10, link: link_1, xyz: [0.0511, 0.1211, 0.105], direction: [0.2487, 0.9686, 0], channel: 9, calibration: nominal}
  - {id: 11, link: link_1, xyz: [-0.0656, 0.0911, 0.135], direction: [-0.6845, 0.729, 0], channel: 10, calibration: nominal}
  - {id: 12, link: link_1, xyz: [-0.0855, 0.067, 0.135], direction: [-0.8443, 0.5358, 0], channel: 11, calibration: nominal}
  - {id: 13, link: link_1, xyz: [-0.0989, 0.0386, 0.135], direction: [-0.9511, 0.309, 0], channel: 12, calibration: nominal}
  - {id: 14, link: link_1, xyz: [-0.1028, -0.0234, 0.135], direction: [-0.9823, -0.1874, 0], channel: 13, calibration: nominal}
  - {id: 15, link: link_1, xyz: [-0.0931, -0.0532, 0.135], direction: [-0.9048, -0.4258, 0], channel: 14, calibration: nominal}
  - {id: 16, link: link_1, xyz: [-0.0763, -0.0797, 0.135], direction: [-0.7705, -0.6374, 0], channel: 15, calibration: nominal}
  - {id: 17, link: link_1, xyz: [-0.0535, -0.1011, 0.135], direction: [-0.5878, -0.809, 0], channel: 16, calibration: nominal}
  - {id: 18, link: link_1, xyz: [-0.026, -0.1162, 0.135], direction: [-0.3681, -0.9298, 0], channel: 17, calibration: nominal}
  - {id: 19, link: link_1, xyz: [0.02, 0.125, 0.225], direction: [0, 1, 0], channel: 18, calibration: nominal}
  - {id: 20, link: link_1, xyz: [0.1163, -0.0797, 0.225], direction: [0.7705, -0.6374, 0], channel: 19, calibration: nominal}
