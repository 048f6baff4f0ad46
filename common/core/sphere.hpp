#pragma once
// The volume and mass of a sphere, in one place. The order of the multiplications is part
// of the result's last bit, so every caller computes them here.
#include <numbers>

namespace cgc {

/// 4/3 pi r^3 [m^3] of a sphere of radius `r` [m].
constexpr double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

/// The mass [kg] of a sphere of density `density` [kg/m^3] and radius `r` [m]
/// (density x 4/3 pi r^3, multiplied left to right as the DEM always has).
constexpr double sphere_mass(double density, double r) {
  return density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

}  // namespace cgc
