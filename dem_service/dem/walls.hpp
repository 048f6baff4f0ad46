#pragma once
// The box faces as planar walls (solver.hpp Walls), acting with the solver's contact law
// (contact.hpp) on a pair of effective mass m_eff = m and radius r_eff = r (an infinitely
// heavy, flat wall), so that the wall restitution equals the pair restitution (DESIGN.md,
// "Stability facts").
#include "core/vec3.hpp"
#include "dem/contact.hpp"
#include "dem/solver.hpp"

namespace cgc::dem {

/// The walls prepared for the force loop: plane positions and which are present.
struct WallSet {
  double lo[3] = {0.0, 0.0, 0.0};  ///< planes of the x-, y-, z- walls [m]
  double hi[3] = {0.0, 0.0, 0.0};  ///< planes of the x+, y+, z+ walls [m]
  bool has_lo[3] = {false, false, false};
  bool has_hi[3] = {false, false, false};

  /// From the user's box.
  static WallSet from(const Walls& w) {
    WallSet s;
    for (int a = 0; a < 3; ++a) {
      s.lo[a] = w.lo[a];
      s.hi[a] = w.hi[a];
      s.has_lo[a] = w.enabled[2 * a];
      s.has_hi[a] = w.enabled[2 * a + 1];
    }
    return s;
  }

  /// Contact of a sphere (centre `x` [m], radius `r` [m]) with the wall normal to `axis`:
  /// true with the overlap `delta` [m] and the sign of the wall's inward normal
  /// (+1 for the lo wall, -1 for the hi wall) when it touches one. The box is wider than
  /// a diameter (checked at set-up), so at most one wall per axis touches.
  bool touch(int axis, const Vec3& x, double r, double& delta, double& sign) const {
    if (has_lo[axis]) {
      const double d = r - (x[axis] - lo[axis]);
      if (d > 0.0) { delta = d; sign = 1.0; return true; }
    }
    if (has_hi[axis]) {
      const double d = r - (hi[axis] - x[axis]);
      if (d > 0.0) { delta = d; sign = -1.0; return true; }
    }
    return false;
  }

  /// Whether the point `x` lies closer than `reach` [m] to a present wall.
  bool near(const Vec3& x, double reach) const {
    for (int a = 0; a < 3; ++a)
      if ((has_lo[a] && x[a] - lo[a] < reach) || (has_hi[a] && hi[a] - x[a] < reach)) return true;
    return false;
  }
};

/// Unit vector along `axis` times `sign`.
inline Vec3 axis_vector(int axis, double sign) {
  Vec3 e;
  e[axis] = sign;
  return e;
}

/// Adds the walls' force [N] and torque [N m] on one particle under contact law `law`
/// (centre `x`, radius `r`, mass `m`; velocity and angular velocity `v`, `w` at the end of
/// the step for the dashpots, `v_move`, `w_move` at mid-step for the spring; contact.hpp).
/// `xi` holds the particle's three wall springs [m], one per axis, advanced by `dt_hist` [s]
/// (contact.hpp) and zeroed when the particle leaves the wall. The contact point is
/// mid-overlap, at r - delta/2 from the centre, as for pairs. `T` is what is assembled of
/// the tangential part (contact.hpp): without friction the springs stay zero.
template <Tangential T, typename Law>
inline void add_wall_forces(const Law& law, const WallSet& walls, const Vec3& x, const Vec3& v,
                            const Vec3& w, const Vec3& v_move, const Vec3& w_move, double r,
                            double m, Vec3* xi, double dt_hist, Vec3& force, Vec3& torque) {
  for (int a = 0; a < 3; ++a) {
    double delta = 0.0, sign = 0.0;
    if (!walls.touch(a, x, r, delta, sign)) {
      xi[a] = Vec3{};
      continue;
    }
    const Vec3 n = axis_vector(a, sign);
    const double arm = r - 0.5 * delta;
    const Vec3 v_rel = v - arm * cross(w, n);
    if constexpr (T == Tangential::kNone) {
      force += law.frictionless_force(law.pair(m, r), n, delta, v_rel).total;
      continue;
    }
    const Vec3 v_mid = v_move - arm * cross(w_move, n);
    const ContactForce f = law.force(law.pair(m, r), n, delta, v_rel, v_mid, xi[a], dt_hist);
    force += f.total;
    if constexpr (T == Tangential::kFull) torque -= arm * cross(n, f.tangential);
  }
}

}  // namespace cgc::dem
