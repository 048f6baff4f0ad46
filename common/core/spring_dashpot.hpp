#pragma once
// Closed forms of the linear spring-dashpot contact (PAPER.md §2), in one place: the DEM's
// law (dem_service/dem/linear_spring_dashpot.hpp) is built on them, and the coupler's
// stability guards (coupler/app/guards.hpp) use them to print the DEM's criteria at
// `--check`, before any DEM runs. Pure arithmetic: the order of the operations is part of
// the DEM's step, so the law calls these and nothing else computes them.
#include <algorithm>
#include <cmath>
#include <numbers>

namespace cgc::spring_dashpot {

/// Damping ratio zeta = -ln e / sqrt(pi^2 + ln^2 e) that gives restitution `e` in (0, 1]
/// (e.g. Tsuji, Tanaka & Ishida 1992).
inline double damping_ratio(double restitution) {
  const double le = std::log(restitution);
  return -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
}

/// Contact duration t_c = pi / (omega_0 sqrt(1 - zeta^2)), omega_0 = sqrt(k_n / m_eff) [s].
inline double contact_time(double k_n, double restitution, double m_eff) {
  const double zeta = damping_ratio(restitution);
  return std::numbers::pi / (std::sqrt(k_n / m_eff) * std::sqrt(1.0 - zeta * zeta));
}

/// The largest step [s] of the DEM's velocity-Verlet scheme in a dense monodisperse
/// packing of particles of mass `m_min` [kg] with Z = 12 neighbours each:
/// 2 (sqrt(1 + 4 zeta^2) - 2 zeta) / omega_max, omega_max^2 = 2 Z k / m_min,
/// k = max(k_n, 7/2 k_t) (the derivation is in linear_spring_dashpot.hpp).
inline double stable_step(double k_n, double k_t_ratio, double restitution, double m_min) {
  constexpr double kNeighbours = 12.0;
  const double k = std::max(k_n, 3.5 * k_t_ratio * k_n);
  const double omega_max = std::sqrt(2.0 * kNeighbours * k / m_min);
  const double zeta = damping_ratio(restitution);
  return 2.0 * (std::sqrt(1.0 + 4.0 * zeta * zeta) - 2.0 * zeta) / omega_max;
}

/// The deepest overlap [m] of a head-on impact at `speed` [m/s] of effective mass `m_eff`:
/// the damped oscillator's first maximum, (v / omega_d) exp(-zeta omega_0 t*) at
/// t* = atan(sqrt(1 - zeta^2) / zeta) / omega_d, omega_d = omega_0 sqrt(1 - zeta^2).
inline double peak_overlap(double k_n, double restitution, double m_eff, double speed) {
  const double zeta = damping_ratio(restitution);
  const double omega0 = std::sqrt(k_n / m_eff), root = std::sqrt(1.0 - zeta * zeta);
  const double omega_d = omega0 * root;
  const double t_peak = (zeta > 0.0 ? std::atan(root / zeta) : 0.5 * std::numbers::pi) / omega_d;
  return speed / omega_d * std::exp(-zeta * omega0 * t_peak) * std::sin(omega_d * t_peak);
}

}  // namespace cgc::spring_dashpot
