# Made by `cellguard placement plan --target 0.9999 --max-spots 48 --samples 3000 --validation 3000 --seed 27 --target-set both --tasks fast-approach.yaml fixed-pose.yaml hand-in-fixture.yaml linear-path.yaml pick-and-place.yaml two-workers.yaml walk-by.yaml`
#   (docs/placement.md, "Planning"):
#   48 of 596 candidate nodes of irb140.yaml and irb140-close.yaml, the best table, short of the target.
# Detection on the validation set: far 99.0 % (95 % CI 98.6 % - 99.4 %), close 96.4 % (95.6 % - 97.0 %);
#   on the target set (both) 97.7 % (97.3 % - 98.1 %): the target 99.99 % (lower bound) not reached.
format: cellguard-spots/1
spots:
  - {id: 1, link: link_1, xyz: [0.02, 0.125, 0.105], direction: [0, 1, 0], channel: 0, calibration: nominal}
  - {id: 2, link: link_1, xyz: [-0.0111, 0.1211, 0.105], direction: [-0.2487, 0.9686, 0], channel: 1, calibration: nominal}
  - {id: 3, link: link_1, xyz: [0.0043, -0.124, 0.105], direction: [-0.1253, -0.9921, 0], channel: 2, calibration: nominal}
  - {id: 4, link: link_1, xyz: [0.0357, -0.124, 0.105], direction: [0.1253, -0.9921, 0], channel: 3, calibration: nominal}
  - {id: 5, link: link_1, xyz: [0.066, -0.1162, 0.105], direction: [0.3681, -0.9298, 0], channel: 4, calibration: nominal}
  - {id: 6, link: link_1, xyz: [0.0935, -0.1011, 0.105], direction: [0.5878, -0.809, 0], channel: 5, calibration: nominal}
  - {id: 7, link: link_1, xyz: [0.0802, 0.1095, 0.105], direction: [0.4818, 0.8763, 0], channel: 6, calibration: nominal}
  - {id: 8, link: link_1, xyz: [0.0511, 0.1211, 0.105], direction: [0.2487, 0.9686, 0], channel: 7, calibration: nominal}
  - {id: 9, link: link_1, xyz: [-0.0402, 0.1095, 0.135], direction: [-0.4818, 0.8763, 0], channel: 8, calibration: nominal}
  - {id: 10, link: link_1, xyz: [-0.0656, 0.0911, 0.135], direction: [-0.6845, 0.729, 0], channel: 9, calibration: nominal}
  - {id: 11, link: link_1, xyz: [-0.1048, 0.0078, 0.135], direction: [-0.998, 0.0628, 0], channel: 10, calibration: nominal}
  - {id: 12, link: link_1, xyz: [-0.1028, -0.0234, 0.135], direction: [-0.9823, -0.1874, 0], channel: 11, calibration: nominal}
  - {id: 13, link: link_1, xyz: [-0.0931, -0.0532, 0.135], direction: [-0.9048, -0.4258, 0], channel: 12, calibration: nominal}
  - {id: 14, link: link_1, xyz: [-0.0763, -0.0797, 0.135], direction: [-0.7705, -0.6374, 0], channel: 13, calibration: nominal}
  - {id: 15, link: link_1, xyz: [-0.0535, -0.1011, 0.135], direction: [-0.5878, -0.809, 0], channel: 14, calibration: nominal}
  - {id: 16, link: link_1, xyz: [-0.026, -0.1162, 0.135], direction: [-0.3681, -0.9298, 0], channel: 15, calibration: nominal}
  - {id: 17, link: link_1, xyz: [0.1428, -0.0234, 0.135], direction: [0.9823, -0.1874, 0], channel: 16, calibration: nominal}
  - {id: 18, link: link_1, xyz: [-0.0989, 0.0386, 0.165], direction: [-0.9511, 0.309, 0], channel: 17, calibration: nominal}
  - {id: 19, link: link_1, xyz: [0.1331, -0.0532, 0.165], direction: [0.9048, -0.4258, 0], channel: 18, calibration: nominal}
  - {id: 20, link: link_1, xyz: [0.1255, 0.067, 0.165], direction: [0.8443, 0.5358, 0], channel: 19, calibration: nominal}
  - {id: 21, link: link_1, xyz: [0.1448, 0.0078, 0.195], direction: [0.998, 0.0628, 0], channel: 20, calibration: nominal}
  - {id: 22, link: link_1, xyz: [0.1389, 0.0386, 0.195], direction: [0.9511, 0.309, 0], channel: 21, calibration: nominal}
  - {id: 23, link: link_1, xyz: [-0.0855, 0.067, 0.225], direction: [-0.8443, 0.5358, 0], channel: 22, calibration: nominal}
  - {id: 24, link: link_1, xyz: [0.1163, -0.0797, 0.225], direction: [0.7705, -0.6374, 0], channel: 23, calibration: nominal}
  - {id: 25, link: link_1, xyz: [0.1056, 0.0911, 0.225], direction: [0.6845, 0.729, 0], channel: 24, calibration: nominal}
  - {id: 26, link: link_3, xyz: [-0.074, -0.05, 0.0688], direction: [0.6442, -0.4496, 0.6188], channel: 25, calibration: nominal}
  - {id: 27, link: link_3, xyz: [-0.074, 0.0808, 0.0263], direction: [0.6442, 0.7274, 0.2363], channel: 26, calibration: nominal}
  - {id: 28, link: link_3, xyz: [0.03, -0.0808, 0.0263], direction: [0, -0.9511, 0.309], channel: 27, calibration: nominal}
  - {id: 29, link: link_3, xyz: [0.082, -0.05, 0.0688], direction: [0.6442, -0.4496, 0.6188], channel: 28, calibration: nominal}
  - {id: 30, link: link_3, xyz: [0.134, -0.0808, 0.0263], direction: [0.6442, -0.7274, 0.2363], channel: 29, calibration: nominal}
  - {id: 31, link: link_3, xyz: [0.134, 0.0808, 0.0263], direction: [0.6442, 0.7274, 0.2363], channel: 30, calibration: nominal}
  - {id: 32, link: link_3, xyz: [-0.1736, 0.025, 0.0344], direction: [-0.866, 0.2939, 0.4045], channel: 31, calibration: nominal}
  - {id: 33, link: link_3, xyz: [-0.1425, -0.0725, -0.0128], direction: [-0.5, -0.8529, -0.1504], channel: 32, calibration: nominal}
  - {id: 34, link: link_3, xyz: [-0.1425, 0.0637, 0.0368], direction: [-0.5, 0.75, 0.433], channel: 33, calibration: nominal}
  - {id: 35, link: link_4, xyz: [-0.135, -0.0469, 0.0374], direction: [0.6442, -0.598, 0.4769], channel: 34, calibration: nominal}
  - {id: 36, link: link_4, xyz: [-0.085, -0.0469, 0.0374], direction: [0, -0.7818, 0.6235], channel: 35, calibration: nominal}
  - {id: 37, link: link_4, xyz: [-0.085, 0.0469, 0.0374], direction: [0, 0.7818, 0.6235], channel: 36, calibration: nominal}
  - {id: 38, link: link_5, xyz: [0.0313, 0.0408, 0.0397], direction: [0.4816, 0.6282, 0.6111], channel: 37, calibration: nominal}
  - {id: 39, link: link_6, xyz: [-0.01, 0, 0.045], direction: [0, 0, 1], channel: 38, calibration: nominal}
  - {id: 40, link: link_4, xyz: [-0.07, 0, 0.06], direction: [0.6442, 0, 0.7648], channel: 39, calibration: nominal}
  - {id: 41, link: link_4, xyz: [-0.07, -0.0386, 0.046], direction: [0.6442, -0.4916, 0.5859], channel: 40, calibration: nominal}
  - {id: 42, link: link_4, xyz: [-0.07, -0.0591, 0.0104], direction: [0.6442, -0.7532, 0.1328], channel: 41, calibration: nominal}
  - {id: 43, link: link_4, xyz: [-0.07, 0.0591, 0.0104], direction: [0.6442, 0.7532, 0.1328], channel: 42, calibration: nominal}
  - {id: 44, link: link_4, xyz: [-0.03, 0.0386, 0.046], direction: [0, 0.6428, 0.766], channel: 43, calibration: nominal}
  - {id: 45, link: link_4, xyz: [-0.03, 0.0386, 0.046], direction: [0.6442, 0.4916, 0.5859], channel: 44, calibration: nominal}
  - {id: 46, link: link_5, xyz: [-0.0164, 0.015, 0.0611], direction: [-0.2516, 0.2305, 0.94], channel: 45, calibration: nominal}
  - {id: 47, link: link_5, xyz: [0.0025, -0.0282, 0.0585], direction: [0.0381, -0.4342, 0.9], channel: 46, calibration: nominal}
  - {id: 48, link: link_5, xyz: [-0.0113, 0.0422, 0.0481], direction: [-0.1746, 0.6495, 0.74], channel: 47, calibration: nominal}
