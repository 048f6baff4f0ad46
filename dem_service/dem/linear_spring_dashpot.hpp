#pragma once
// The contact law of PAPER.md §2 ("linear_spring_dashpot", the default), a law of
// contact.hpp shared by particle pairs and walls: a linear spring-dashpot normal force and
// an incremental tangential spring-dashpot limited by Coulomb friction (Cundall & Strack
// 1979, Geotechnique 29:47; the history handling as in LAMMPS pair gran/hooke/history,
// Brilliantov et al. 1996 / Silbert et al. 2001), with its closed forms: damping ratio
// from the restitution, damping coefficient, contact time and stable step.
//
// The normal force is not clipped at zero: the dashpot may pull briefly at the end of a
// contact. That keeps the analytic restitution e and contact time t_c of PAPER.md §2 exact
// (they are those of the damped oscillator released at zero overlap).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/spring_dashpot.hpp"
#include "core/vec3.hpp"
#include "dem/contact.hpp"
#include "dem/solver.hpp"

namespace cgc::dem {

/// The linear spring-dashpot law: its coefficients, the same for every contact.
struct LinearSpringDashpot {
  double k_n = 0.0;               ///< normal stiffness [N/m]
  double k_t = 0.0;               ///< tangential stiffness [N/m]
  double two_zeta_sqrt_kn = 0.0;  ///< 2 zeta sqrt(k_n) [sqrt(N/m)]: C_n = it * sqrt(m_eff)
  double c_t_ratio = 0.0;         ///< C_t / C_n [-]
  double mu = 0.0;                ///< Coulomb friction coefficient [-]

  /// The constant of one contact: its normal damping.
  struct Pair {
    double c_n = 0.0;  ///< C_n = 2 zeta sqrt(k_n m_eff) [kg/s]
  };

  /// Damping ratio zeta that gives restitution `e` in (0, 1] (core/spring_dashpot.hpp).
  static double damping_ratio(double restitution) { return spring_dashpot::damping_ratio(restitution); }

  /// Normal damping C_n = 2 zeta sqrt(k_n m_eff) [kg/s] of a contact of effective mass
  /// `m_eff` [kg] (PAPER.md §2); a wall contact has m_eff = m.
  static double damping_coefficient(const ContactParams& c, double m_eff) {
    return 2.0 * damping_ratio(c.restitution) * std::sqrt(c.k_n * m_eff);
  }

  /// Contact duration t_c = pi / (omega_0 sqrt(1 - zeta^2)), omega_0 = sqrt(k_n / m_eff)
  /// [s], of a contact of effective mass `m_eff` [kg] (PAPER.md §2).
  static double contact_time(const ContactParams& c, double m_eff) {
    return spring_dashpot::contact_time(c.k_n, c.restitution, m_eff);
  }

  /// The largest step [s] the solver's scheme is stable at in a dense monodisperse packing
  /// of particles of the lightest mass m_min of `particles`:
  /// 2 (sqrt(1 + 4 zeta^2) - 2 zeta) / omega_max with omega_max^2 = 2 Z k / m_min, Z = 12
  /// neighbours, k = max(k_n, 7/2 k_t) (the tangential mode of a solid sphere has mass
  /// 2/7 m). About 0.118 t_c for e = 0.5. InputError if `particles` is empty.
  static double stable_time_step(const ContactParams& c, const std::vector<Particle>& particles) {
    // Gershgorin: the stiffness matrix row of a particle touching Z others holds Z k on
    // the diagonal and Z entries of size k off it, so omega_max^2 <= 2 Z k / m.
    // The scheme of solver.cpp (velocity Verlet, dashpot fed the predicted velocity
    // v_n + dt a_n) on x'' = -omega^2 x - 2 zeta omega x' loses stability through the
    // eigenvalue -1 of its (x, v, a) map, at omega dt = 2 (sqrt(1 + 4 zeta^2) - 2 zeta)
    // (1.316 for e = 0.5; checked against the map's spectral radius numerically). With
    // tau = omega dt: the eigenvector of -1 has v = 0 (from the velocity update) and
    // x = -tau^2 a / 4 (from the position update), and the acceleration update then gives
    // tau^2 / 4 + 2 zeta tau - 1 = 0.
    const double m_min = lightest_mass(particles, "stable_time_step");
    return spring_dashpot::stable_step(c.k_n, c.k_t_ratio, c.restitution, m_min);
  }

  /// Derives the law from the user's parameters.
  static LinearSpringDashpot from(const ContactParams& c) {
    LinearSpringDashpot law;
    law.k_n = c.k_n;
    law.k_t = c.k_t_ratio * c.k_n;
    law.two_zeta_sqrt_kn = 2.0 * damping_ratio(c.restitution) * std::sqrt(c.k_n);
    law.c_t_ratio = c.damping_t_ratio;
    law.mu = c.friction;
    return law;
  }

  /// The damping of a contact of effective mass `m_eff` [kg]; the radius plays no part.
  Pair pair(double m_eff, double /*r_eff*/) const { return {two_zeta_sqrt_kn * std::sqrt(m_eff)}; }

  /// The force on body i (contact.hpp has the arguments). The dashpots see `v_rel`; the
  /// tangential spring is advanced by the tangential part of `v_move` times `dt_hist`.
  ///
  /// `xi` is i's displacement relative to the other body, accumulated over the life of the
  /// contact. On entry it is the value after the previous step; it is first turned into
  /// the current tangent plane (projected, then rescaled to its old length, so a turning
  /// contact keeps its stored force), then advanced. When the trial force
  /// -k_t xi - C_t v_t exceeds mu |F_n| it is scaled back to the Coulomb bound and xi reset
  /// to the spring length that gives the bound (sliding).
  ContactForce force(const Pair& pair, const Vec3& n, double delta, const Vec3& v_rel,
                     const Vec3& v_move, Vec3& xi, double dt_hist) const {
    // Without a branch, so that the solver's loop over a batch of contacts vectorises:
    // every alternative is computed and the right one selected (the others may be NaN or
    // infinite; they are dropped). The values are those of the branches they replace.
    const double c_n = pair.c_n;
    const double vn = dot(v_rel, n);
    const double fn = normal(pair, delta, vn);  // > 0 repulsive
    const Vec3 vt = v_rel - vn * n;

    // Turn the stored spring into the current tangent plane, keeping its length: project,
    // then rescale by 1 / sqrt(1 - q), q = (xi . n)^2 / |xi|^2. A contact turns by
    // ~1e-4 rad a step, so q ~ 1e-8: there the series 1 + q/2 + 3q^2/8 is exact to
    // round-off (next term 5q^3/16 < 3e-16 for q < 1e-5). A zero spring stays as it is.
    const double xi2_old = dot(xi, xi);
    const double xn = dot(xi, n);
    const Vec3 projected = xi - xn * n;
    const double q = xn * xn / xi2_old;
    const double xi2_new = dot(projected, projected);
    const double series = 1.0 + q * (0.5 + 0.375 * q), root = std::sqrt(xi2_old / xi2_new);
    const double rescale = q < 1e-5 ? series : (xi2_new > 0.0 ? root : 1.0);
    xi = select(xi2_old > 0.0, projected * rescale, xi);
    xi += (v_move - dot(v_move, n) * n) * dt_hist;

    const double c_t = c_t_ratio * c_n;
    const Vec3 trial = -k_t * xi - c_t * vt;
    const double ft2 = dot(trial, trial);
    const double limit = mu * std::fabs(fn);
    // Sliding: the Coulomb bound, the spring reset so that it alone (with the dashpot)
    // gives it.
    const bool sliding = ft2 > limit * limit;
    const Vec3 bound = trial * (limit / std::sqrt(ft2));
    const Vec3 ft = select(sliding, bound, trial);
    xi = select(sliding, (bound + c_t * vt) * (-1.0 / k_t), xi);
    ContactForce out;  // the tangential part copied by component: GCC 12 vectorises no loop
    out.total = fn * n + ft;  // over contacts through the copy of a whole Vec3 here
    out.tangential.x = ft.x, out.tangential.y = ft.y, out.tangential.z = ft.z;
    return out;
  }

  /// The force on body i without friction (mu = 0; contact.hpp): the normal spring-dashpot
  /// alone, the same as force() gives at mu = 0, where the Coulomb bound is zero.
  ContactForce frictionless_force(const Pair& pair, const Vec3& n, double delta, const Vec3& v_rel) const {
    return {normal(pair, delta, dot(v_rel, n)) * n, Vec3{}};
  }
  /// k_n delta^2 / 2 + k_t |xi|^2 / 2 [J].
  double elastic_energy(const Pair& /*pair*/, double delta, const Vec3& xi) const {
    return 0.5 * k_n * delta * delta + 0.5 * k_t * dot(xi, xi);
  }

 private:
  /// The normal force k_n delta - C_n v_n [N] (> 0 repulsive) at normal approach speed
  /// -`vn` [m/s].
  double normal(const Pair& pair, double delta, double vn) const { return k_n * delta - pair.c_n * vn; }
};

}  // namespace cgc::dem
