#pragma once
// The contact law of PAPER.md §2, shared by particle pairs and walls: a linear
// spring-dashpot normal force and an incremental tangential spring-dashpot limited by
// Coulomb friction (Cundall & Strack 1979, Geotechnique 29:47; the history handling as
// in LAMMPS pair gran/hooke/history, Brilliantov et al. 1996 / Silbert et al. 2001).
//
// The normal force is not clipped at zero: the dashpot may pull briefly at the end of a
// contact. That keeps the analytic restitution e and contact time t_c of PAPER.md §2 exact
// (they are those of the damped oscillator released at zero overlap).
#include <cmath>

#include "core/vec3.hpp"
#include "dem/solver.hpp"

namespace cgc::dem {

/// The coefficients of the contact law that are the same for every contact.
struct ContactLaw {
  double k_n = 0.0;             ///< normal stiffness [N/m]
  double k_t = 0.0;             ///< tangential stiffness [N/m]
  double two_zeta_sqrt_kn = 0.0;  ///< 2 zeta sqrt(k_n) [sqrt(N/m)]: C_n = it * sqrt(m_eff)
  double c_t_ratio = 0.0;       ///< C_t / C_n [-]
  double mu = 0.0;              ///< Coulomb friction coefficient [-]

  /// Derives the law from the user's parameters.
  static ContactLaw from(const ContactParams& c) {
    ContactLaw law;
    law.k_n = c.k_n;
    law.k_t = c.k_t_ratio * c.k_n;
    law.two_zeta_sqrt_kn = 2.0 * damping_ratio(c.restitution) * std::sqrt(c.k_n);
    law.c_t_ratio = c.damping_t_ratio;
    law.mu = c.friction;
    return law;
  }
};

/// Force on the first body of a contact [N] and its tangential part [N].
struct ContactForce {
  Vec3 total;
  Vec3 tangential;
};

/// The normal damping C_n = 2 zeta sqrt(k_n m_eff) [kg/s] of a contact of effective mass
/// `m_eff` [kg] (PAPER.md §2).
inline double damping_of(const ContactLaw& law, double m_eff) {
  return law.two_zeta_sqrt_kn * std::sqrt(m_eff);
}

/// The force on body i of a contact with unit normal `n` (pointing from the other body
/// to i), overlap `delta` [m] > 0 and normal damping `c_n` [kg/s] (damping_of). The dashpots see
/// `v_rel` [m/s], the velocity of i's contact point relative to the other body's at the
/// end of the step (predicted; solver.cpp); the tangential spring is advanced by the
/// tangential part of `v_move` [m/s], the same relative velocity at mid-step, which is
/// what moves the positions, times `dt_hist` [s].
///
/// `xi` [m] is the tangential spring of the contact (i's displacement relative to the
/// other body, accumulated over the life of the contact). On entry it is the value after
/// the previous step; it is first turned into the current tangent plane (projected, then
/// rescaled to its old length, so a turning contact keeps its stored force), then
/// advanced. When the trial force -k_t xi - C_t v_t exceeds mu |F_n| it is scaled back to
/// the Coulomb bound and xi reset to the spring length that gives the bound (sliding).
inline ContactForce contact_force(const ContactLaw& law, const Vec3& n, double delta,
                                  const Vec3& v_rel, const Vec3& v_move, double c_n,
                                  Vec3& xi, double dt_hist) {
  const double vn = dot(v_rel, n);
  const double fn = law.k_n * delta - c_n * vn;  // > 0 repulsive
  const Vec3 vt = v_rel - vn * n;

  // Turn the stored spring into the current tangent plane, keeping its length: project,
  // then rescale by 1 / sqrt(1 - q), q = (xi . n)^2 / |xi|^2. A contact turns by
  // ~1e-4 rad a step, so q ~ 1e-8: there the series 1 + q/2 + 3q^2/8 is exact to
  // round-off (next term 5q^3/16 < 3e-16 for q < 1e-5) and saves a square root.
  const double xi2_old = dot(xi, xi);
  if (xi2_old > 0.0) {
    const double xn = dot(xi, n);
    xi -= xn * n;
    const double q = xn * xn / xi2_old;
    if (q < 1e-5) {
      xi *= 1.0 + q * (0.5 + 0.375 * q);
    } else {
      const double xi2_new = dot(xi, xi);
      if (xi2_new > 0.0) xi *= std::sqrt(xi2_old / xi2_new);
    }
  }
  xi += (v_move - dot(v_move, n) * n) * dt_hist;

  const double c_t = law.c_t_ratio * c_n;
  Vec3 ft = -law.k_t * xi - c_t * vt;
  const double ft2 = dot(ft, ft);
  const double limit = law.mu * std::fabs(fn);
  if (ft2 > limit * limit) {
    // Sliding: Coulomb bound, spring reset so that it alone (with the dashpot) gives it.
    ft *= limit / std::sqrt(ft2);
    xi = (ft + c_t * vt) * (-1.0 / law.k_t);
  }
  return {fn * n + ft, ft};
}

}  // namespace cgc::dem
