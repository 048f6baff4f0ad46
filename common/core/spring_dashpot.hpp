#pragma once
// The linear spring-dashpot contact of PAPER.md §2 in closed form: damping ratio from the
// restitution, damping coefficient and contact duration for a pair of effective mass
// m_eff (m_eff = m for a particle on a wall). Shared by the DEM solver and the coupler's
// choice of time step.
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

}  // namespace cgc
