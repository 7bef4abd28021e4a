#include "control/contact_limits.hpp"

#include <cmath>

namespace cellguard::control {
namespace {

constexpr double kNewtonPerMillimetre = 1000.0;  // N/mm -> N/m
// Arms: from the floor (bending) to the hands raised above the head.
constexpr double kArmLowest = 0.0;
constexpr double kArmHighest = 1.30;

// Annex A, Tables A.2 and A.3 (quasi-static force, spring constant, effective mass), in BodyRegion order.
// Heights: the head from the chin (0.870 of the stature) up, the neck from the shoulders (0.818), the
// trunk between the hips (0.530) and the shoulders, the thighs between the knees (0.285) and the hips,
// the lower legs below the knees; each band widened by a few hundredths for the segments' own thickness.
constexpr std::array<BodyRegionLimits, kBodyRegions> kLimits{{
    {"skull/forehead", 130.0, 150.0 * kNewtonPerMillimetre, 4.4, false, 0.85, 1.00},
    {"face", 65.0, 75.0 * kNewtonPerMillimetre, 4.4, false, 0.85, 0.96},
    {"neck", 150.0, 50.0 * kNewtonPerMillimetre, 1.2, true, 0.80, 0.89},
    {"back/shoulders", 210.0, 35.0 * kNewtonPerMillimetre, 40.0, true, 0.60, 0.85},
    {"chest", 140.0, 25.0 * kNewtonPerMillimetre, 40.0, true, 0.65, 0.83},
    {"abdomen", 110.0, 10.0 * kNewtonPerMillimetre, 40.0, true, 0.52, 0.72},
    {"pelvis", 180.0, 25.0 * kNewtonPerMillimetre, 40.0, true, 0.45, 0.60},
    {"upper arm/elbow", 150.0, 30.0 * kNewtonPerMillimetre, 3.0, true, kArmLowest, kArmHighest},
    {"lower arm/wrist", 160.0, 40.0 * kNewtonPerMillimetre, 2.0, true, kArmLowest, kArmHighest},
    {"hand/fingers", 140.0, 75.0 * kNewtonPerMillimetre, 0.6, true, kArmLowest, kArmHighest},
    {"thighs/knees", 220.0, 50.0 * kNewtonPerMillimetre, 75.0, true, 0.25, 0.55},
    {"lower legs", 130.0, 60.0 * kNewtonPerMillimetre, 75.0, true, 0.00, 0.30},
}};

double energy_speed(double force_n, const BodyRegionLimits& limits, double robot_mass_kg) noexcept {
  const double mu = reduced_mass(limits.effective_mass_kg, robot_mass_kg);
  return force_n / std::sqrt(mu * limits.stiffness_n_per_m);
}

}  // namespace

const BodyRegionLimits& body_region_limits(BodyRegion region) noexcept {
  return kLimits[static_cast<std::size_t>(region) % kBodyRegions];
}

const char* to_string(BodyRegion region) noexcept { return body_region_limits(region).name; }

double robot_effective_mass(double moving_mass_kg, double payload_kg) noexcept {
  return 0.5 * moving_mass_kg + payload_kg;
}

double reduced_mass(double body_mass_kg, double robot_mass_kg) noexcept {
  return 1.0 / (1.0 / body_mass_kg + 1.0 / robot_mass_kg);
}

double transient_speed_limit(BodyRegion region, double robot_mass_kg) noexcept {
  const BodyRegionLimits& limits = body_region_limits(region);
  if (!limits.transient_admissible) return 0.0;
  return energy_speed(2.0 * limits.quasi_static_force_n, limits, robot_mass_kg);
}

double quasi_static_speed_limit(BodyRegion region, double robot_mass_kg) noexcept {
  const BodyRegionLimits& limits = body_region_limits(region);
  return energy_speed(limits.quasi_static_force_n, limits, robot_mass_kg);
}

std::uint32_t regions_at_height(double z_m, double half_height_m, double shortest_m,
                                double tallest_m) noexcept {
  std::uint32_t present = 0;
  for (std::size_t i = 0; i < kBodyRegions; ++i) {
    // The band over every stature in range: from its lowest on the shortest to its highest on the tallest.
    const double lowest = kLimits[i].lowest_fraction * shortest_m;
    const double highest = kLimits[i].highest_fraction * tallest_m;
    if (z_m + half_height_m >= lowest && z_m - half_height_m <= highest) present |= 1u << i;
  }
  return present;
}

}  // namespace cellguard::control
