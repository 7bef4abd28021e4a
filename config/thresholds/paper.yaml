# Task-release thresholds of the paper (Sec. VI): preset for comparison with the paper.
# They were set for the paper's field; on this project's danger field (config/cellguard.yaml `danger_field:`)
# a point at the sensors' range (0.8 m) already releases the orientation task, see docs/controller.md.
# Use: `controller: {thresholds: thresholds/paper.yaml}` in a cell configuration.
delta_th: 11.5        # position task (19): m falls between delta_th (1 -/+ epsilon) = 9.775 .. 13.225
epsilon: 0.15
delta_th_f: 7.5       # orientation task (21): f falls between delta_th_f (1 -/+ epsilon_f) = 5.625 .. 9.375
epsilon_f: 0.25
