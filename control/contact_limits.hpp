#pragma once
// ISO/TS 15066 Annex A: the body regions, their force limits, spring constants and effective masses, and
// the largest relative speed of a transient contact with a robot of a given effective mass. Pure, no
// allocation. The figures are secondary (two public transcriptions of Annex A that agree, see
// docs/safety-case.md): a cell's risk assessment checks them against a licensed copy of the standard.

#include <array>
#include <cstddef>
#include <cstdint>

namespace cellguard::control {

// Annex A's body regions (Table A.2), in its order.
enum class BodyRegion : std::uint8_t {
  kSkullForehead,
  kFace,
  kNeck,
  kBackShoulders,
  kChest,
  kAbdomen,
  kPelvis,
  kUpperArmElbow,
  kLowerArmWrist,
  kHandFingers,
  kThighsKnees,
  kLowerLegs,
};
inline constexpr std::size_t kBodyRegions = 12;

struct BodyRegionLimits {
  const char* name = "";
  double quasi_static_force_n = 0.0;  // F, quasi-static contact
  double stiffness_n_per_m = 0.0;     // k, the region's spring constant
  double effective_mass_kg = 0.0;     // m_H
  bool transient_admissible = true;   // skull, forehead and face: no transient contact is admissible
  // Where the region can be on a standing person, as fractions of the stature (from the floor up):
  // Drillis and Contini's segment proportions (docs/references.md). The arms reach every height from the
  // floor (bending) to above the head.
  double lowest_fraction = 0.0;
  double highest_fraction = 0.0;
};

const BodyRegionLimits& body_region_limits(BodyRegion region) noexcept;
const char* to_string(BodyRegion region) noexcept;

// The robot's effective mass of the Annex A energy model, m_R = M/2 + m_L (M: the moving parts, m_L: tool
// and workpiece).
double robot_effective_mass(double moving_mass_kg, double payload_kg) noexcept;

// mu = (1/m_H + 1/m_R)^-1.
double reduced_mass(double body_mass_kg, double robot_mass_kg) noexcept;

// The largest relative speed of a transient contact with `region`: v = F_max / sqrt(mu k), F_max twice the
// quasi-static force. 0 for a region where no transient contact is admissible (skull, forehead, face).
double transient_speed_limit(BodyRegion region, double robot_mass_kg) noexcept;

// The same energy bound with the quasi-static force (not doubled), admissible or not: the speed at which a
// contact's peak force stays at the quasi-static limit. Used where a head can be (see PresenceLimitParams).
double quasi_static_speed_limit(BodyRegion region, double robot_mass_kg) noexcept;

// The body regions of a standing person of stature in [shortest, tallest] that can be within `half_height`
// of the height `z` above the floor, as a bit set (bit i: BodyRegion i).
std::uint32_t regions_at_height(double z_m, double half_height_m, double shortest_m,
                                double tallest_m) noexcept;

}  // namespace cellguard::control
