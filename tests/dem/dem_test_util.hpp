#pragma once
// Shared set-up for the dem_core tests. Masses and contact times are recomputed here from
// their textbook formulas, never taken from the code under test.
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "core/vec3.hpp"
#include "dem/solver.hpp"

namespace cgc::dem::test {

inline constexpr double kG = 9.81;        // [m/s^2]
inline constexpr double kRho = 1000.0;    // PAPER.md Table 1 [kg/m^3]
inline constexpr double kRadius = 3e-3;   // the paper's 6 mm grains [m]

/// Mass of a sphere [kg].
inline double sphere_mass(double r, double rho = kRho) {
  return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

/// t_c = pi / sqrt(k / m_eff - (C / 2 m_eff)^2) with C = 2 zeta sqrt(k m_eff),
/// zeta = -ln e / sqrt(pi^2 + ln^2 e): the half period of the damped oscillator.
inline double analytic_contact_time(double k, double e, double m_eff) {
  const double le = std::log(e);
  const double zeta = -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
  const double c = 2.0 * zeta * std::sqrt(k * m_eff);
  return std::numbers::pi / std::sqrt(k / m_eff - (c / (2.0 * m_eff)) * (c / (2.0 * m_eff)));
}

/// Paper parameters (Table 1), no gravity, no walls, dt unset.
inline Params free_space() {
  Params p;
  p.gravity = Vec3{};
  for (bool& on : p.walls.enabled) on = false;
  return p;
}

/// Paper parameters, no gravity, the six walls of the cube [0, box]^3, elastic (e = 1) and
/// frictionless; dt unset.
inline Params elastic_box(double box) {
  Params p;
  p.gravity = Vec3{};
  p.walls.lo = {0, 0, 0};
  p.walls.hi = {box, box, box};
  p.contact.restitution = 1.0;
  p.contact.friction = 0.0;
  return p;
}

/// The energy of the particles of `s` in the box [0, box]^3 with its six walls, formed
/// here from the public state: kinetic and rotational (I = 2/5 m r^2, m of density kRho),
/// m g y, and k_n delta^2 / 2 over every overlap with a wall and between every two
/// particles (O(N^2)). `kinetic` gets the kinetic and rotational part.
inline double box_energy(const Solver& s, double k_n, double box, double g, double& kinetic) {
  const std::vector<Vec3> x = s.positions(), v = s.velocities(), w = s.angular_velocities();
  const std::vector<double> r = s.radii();
  kinetic = 0.0;
  double e = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double m = sphere_mass(r[i]), inertia = 0.4 * m * r[i] * r[i];
    kinetic += 0.5 * m * dot(v[i], v[i]) + 0.5 * inertia * dot(w[i], w[i]);
    e += m * g * x[i].y;
    for (int a = 0; a < 3; ++a) {  // walls
      const double lo = r[i] - x[i][a], hi = r[i] - (box - x[i][a]);
      if (lo > 0) e += 0.5 * k_n * lo * lo;
      if (hi > 0) e += 0.5 * k_n * hi * hi;
    }
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double delta = r[i] + r[j] - norm(x[i] - x[j]);
      if (delta > 0) e += 0.5 * k_n * delta * delta;
    }
  }
  return e + kinetic;
}

/// Deterministic uniform numbers in [-0.5, 0.5) (64-bit LCG, Knuth's MMIX constants).
struct Lcg {
  unsigned long long s;
  double next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53 - 0.5;
  }
};

/// The same vectors bit for bit (the determinism and resume checks).
inline bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

/// A particle at `x` with velocity `v`.
inline Particle particle(Vec3 x, Vec3 v = {}, double r = kRadius, Vec3 w = {}) {
  Particle q;
  q.position = x;
  q.velocity = v;
  q.angular_velocity = w;
  q.radius = r;
  q.density = kRho;
  return q;
}

}  // namespace cgc::dem::test
