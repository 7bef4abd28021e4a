# Placement set-up of the IRB 140 for close approaches (docs/placement.md, "Close approaches"): a hand held
# 0.03-0.25 m from a random point of the upper arm, the forearm, the wrist or the flange, the person standing
# where the arm reaches it, and a detection counted only where a beam meets the person within 0.45 m of the
# robot's surface (a torso seen 0.6 m away while the hand is at the wrist does not raise the level). With
# `--tasks config/scenarios/*.yaml` the robot stands in the tasks' poses. The node regions are those of
# irb140.yaml beyond the column, finer on the forearm, the wrist and the flange.
format: cellguard-placement/1
standoff: 0.005
regions:
  - {link: link_2, surface: side, spacing: 0.05}
  - {link: link_2, surface: end_b, spacing: 0.05}
  - {link: link_3, surface: side, spacing: 0.05, tilts: [0, 0.7]}
  - {link: link_3, surface: end_a, spacing: 0.05}
  - {link: link_4, surface: side, spacing: 0.04, tilts: [0, 0.7]}
  - {link: link_5, surface: side, spacing: 0.03}
  - {link: link_6, surface: side, spacing: 0.03, tilts: [0, 0.7]}
person:
  stature: [1.50, 1.95]
  close_reach: 1.0             # every sample a close approach
  close_gap: [0.03, 0.25]      # m from the link's surface to the hand's centre (arm radius 0.05 m)
  close_seen_within: 0.45      # m from the robot's surface to the point a beam meets
