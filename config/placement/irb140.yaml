# Placement set-up of the IRB 140 (docs/placement.md): the surface regions that may carry a spot and where
# the person of the Monte Carlo samples stands. Units: m, rad.
format: cellguard-placement/1
standoff: 0.005
regions:
  # The column carries the ring that meets the legs whatever the arm does (docs/placement.md): a finer grid
  # there, 25 directions around it at 8 heights, of which the base's envelope blocks the lowest.
  - {link: link_1, surface: side, spacing: 0.03}
  - {link: link_2, surface: side, spacing: 0.05}
  - {link: link_2, surface: end_b, spacing: 0.05}
  - {link: link_3, surface: side, spacing: 0.05, tilts: [0, 0.7]}
  - {link: link_3, surface: end_a, spacing: 0.05}
  - {link: link_4, surface: side, spacing: 0.05, tilts: [0, 0.7]}
  - {link: link_5, surface: side, spacing: 0.05}
  - {link: link_6, surface: side, spacing: 0.05, tilts: [0, 0.7]}
person:
  radius: [0.45, 0.81]    # the person's centre within the working range (0.81 m at axis 5)
  azimuth: [-3.14159, 3.14159]
  stature: [1.50, 1.95]
