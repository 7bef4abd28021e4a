# Nominal calibration of the Sharp GP2Y0A02YK0F: the datasheet's typical curve (digitised from its plot;
# no official table exists). Used for spots without their own table. Parts spread about +-12 %, so every
# spot should get its own table (cellguard calibrate). Must stay equal to kNominalCurve in
# drivers/sensing/nominal_curve.hpp (a test checks it).
format: sharp-calibration/1
spot: nominal
sensor: GP2Y0A02YK0F
points:  # distance_m increasing, volts strictly decreasing; interpolated linearly in 1/V
  - {distance_m: 0.15, volts: 2.80}
  - {distance_m: 0.20, volts: 2.50}
  - {distance_m: 0.30, volts: 2.00}
  - {distance_m: 0.40, volts: 1.55}
  - {distance_m: 0.50, volts: 1.24}
  - {distance_m: 0.60, volts: 1.05}
  - {distance_m: 0.70, volts: 0.905}
  - {distance_m: 0.80, volts: 0.82}
  - {distance_m: 0.90, volts: 0.70}
  - {distance_m: 1.00, volts: 0.66}
  - {distance_m: 1.10, volts: 0.60}
  - {distance_m: 1.20, volts: 0.55}
  - {distance_m: 1.30, volts: 0.50}
  - {distance_m: 1.40, volts: 0.455}
  - {distance_m: 1.50, volts: 0.435}
