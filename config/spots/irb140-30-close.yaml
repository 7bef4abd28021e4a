# Made by `cellguard placement optimise --keep irb140-22.yaml --spots 8 --objective coverage
#   --samples 3000 --validation 3000 --seed 1 --setup irb140-close.yaml --tasks fast-approach.yaml fixed-pose.yaml hand-in-fixture.yaml linear-path.yaml pick-and-place.yaml two-workers.yaml walk-by.yaml --out irb140-30-close.yaml` (docs/placement.md):
#   the 22 spots of irb140-22.yaml and 8 of 266 candidate nodes of irb140-close.yaml, maximum coverage solved exactly (CBC).
# Detection probability (at least one spot meets the person): optimisation set 94.6 %,
#   validation set 94.4 % (95 % CI 93.6 % - 95.2 %), gap to the optimum 0.00 %;
#   the configured table irb140-22.yaml on the same sets: 82.3 % / 81.8 %.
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
  - {id: 18, link: link_5, xyz: [0, -0.046, 0.046], direction: [0, -0.7071, 0.7071], channel: 17, calibration: nominal}
  - {id: 19, link: link_6, xyz: [-0.017, 0, 0.045], direction: [0.644, 0, 0.765], channel: 18, calibration: nominal}
  - {id: 20, link: link_6, xyz: [-0.017, -0.032, 0.032], direction: [0.644, -0.541, 0.541], channel: 19, calibration: nominal}
  - {id: 21, link: link_5, xyz: [0, 0.046, 0.046], direction: [0, 0.7071, 0.7071], channel: 20, calibration: nominal}
  - {id: 22, link: link_6, xyz: [-0.017, 0.032, 0.032], direction: [0.644, 0.541, 0.541], channel: 21, calibration: nominal}
  - {id: 23, link: link_3, xyz: [0.082, -0.0808, 0.0263], direction: [0, -0.9511, 0.309], channel: 22, calibration: nominal}
  - {id: 24, link: link_3, xyz: [0.082, 0.0808, 0.0263], direction: [0, 0.9511, 0.309], channel: 23, calibration: nominal}
  - {id: 25, link: link_3, xyz: [-0.1736, 0.025, 0.0344], direction: [-0.866, 0.2939, 0.4045], channel: 24, calibration: nominal}
  - {id: 26, link: link_3, xyz: [-0.1425, -0.0638, 0.0368], direction: [-0.5, -0.75, 0.433], channel: 25, calibration: nominal}
  - {id: 27, link: link_3, xyz: [-0.1425, 0.0637, 0.0368], direction: [-0.5, 0.75, 0.433], channel: 26, calibration: nominal}
  - {id: 28, link: link_4, xyz: [-0.11, -0.0591, 0.0104], direction: [0, -0.9848, 0.1736], channel: 27, calibration: nominal}
  - {id: 29, link: link_4, xyz: [-0.11, 0.0591, 0.0104], direction: [0.6442, 0.7532, 0.1328], channel: 28, calibration: nominal}
  - {id: 30, link: link_5, xyz: [0.0025, -0.0282, 0.0585], direction: [0.0381, -0.4342, 0.9], channel: 29, calibration: nominal}
