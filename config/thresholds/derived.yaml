# Task-release thresholds derived for this project's danger field (config/cellguard.yaml `danger_field:`,
# wire model base_link .. tcp, static_gain = kinetic_gain = 1), not copied from the paper (paper.yaml).
# Each band edge is the median CDF of a reference situation: a point at the given distance from the axis of
# the forearm (link_3 -> link_4), perpendicular to its midpoint, robot at rest in the 9 task poses of
# config/scenarios/*.yaml, 16 directions around the forearm (the forearm the nearest segment, the point not
# on the robot nor in a known obstacle). Values rounded so that each band lies just inside the medians.
# Derivation, spread and speeds: docs/controller.md; recomputed by tests/controller/threshold_derivation_test.
delta_th: 11.81       # m (19) falls from 1 at 10.676 (median CDF at 0.40 m: 10.674) to 0 at 12.944 (0.30 m: 12.947)
epsilon: 0.096
delta_th_f: 8.475     # f (21) falls from 1 at 7.551 (median CDF at 0.62 m: 7.547) to 0 at 9.399 (0.48 m: 9.408)
epsilon_f: 0.109
