#pragma once
// The linear spring-dashpot contact of PAPER.md §2 in closed form: damping ratio from the
// restitution, damping coefficient and contact duration for a pair of effective mass
// m_eff (m_eff = m for a particle on a wall). Shared by the DEM solver and the coupler's
// choice of time step.
#include <algorithm>
#include <cmath>
#include <numbers>

namespace cgc {

/// zeta = -ln(e) / sqrt(pi^2 + ln(e)^2), for restitution e in (0, 1].
inline double damping_ratio(double restitution) {
  const double le = std::log(restitution);
  return -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
}

/// C_n = 2 zeta sqrt(k_n m_eff) [kg/s].
inline double damping_coefficient(double k_n, double restitution, double m_eff) {
  return 2.0 * damping_ratio(restitution) * std::sqrt(k_n * m_eff);
}

/// t_c = pi / (omega_0 sqrt(1 - zeta^2)), omega_0 = sqrt(k_n / m_eff) [s].
inline double contact_time(double k_n, double restitution, double m_eff) {
  const double zeta = damping_ratio(restitution);
  return std::numbers::pi / (std::sqrt(k_n / m_eff) * std::sqrt(1.0 - zeta * zeta));
}

/// The largest DEM step [s] the solver's scheme is stable at in a dense monodisperse
/// packing of particles of the lightest mass `m_min` [kg]: velocity Verlet with the
/// dashpot fed the predicted velocity loses stability at omega dt = 2 (sqrt(1 + 4 zeta^2)
/// - 2 zeta), and omega_max^2 <= 2 Z k / m_min (Gershgorin, Z = 12 neighbours,
/// k = max(k_n, 7/2 k_t): the tangential mode of a solid sphere has mass 2/7 m).
/// About 0.118 t_c for e = 0.5. Derivation in dem_service/dem/time_step.cpp.
inline double stable_time_step(double k_n, double k_t_ratio, double restitution, double m_min) {
  constexpr double kNeighbours = 12.0;
  const double k = std::max(k_n, 3.5 * k_t_ratio * k_n);
  const double omega_max = std::sqrt(2.0 * kNeighbours * k / m_min);
  const double zeta = damping_ratio(restitution);
  return 2.0 * (std::sqrt(1.0 + 4.0 * zeta * zeta) - 2.0 * zeta) / omega_max;
}

}  // namespace cgc
