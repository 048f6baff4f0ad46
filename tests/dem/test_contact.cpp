// Normal impacts against the analytic linear spring-dashpot answers of PAPER.md §2:
// restitution e and contact duration t_c, for pairs (m_eff = m_i m_j / (m_i + m_j)) and
// walls (m_eff = m).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::analytic_contact_time;
using test::free_space;
using test::particle;
using test::sphere_mass;

struct Impact {
  double restitution;    // measured: separation speed / approach speed
  double duration;       // measured contact time [s]
};

// Runs one head-on impact and measures e and the time between the gap's zero
// crossings (linearly interpolated between steps: outside the contact the gap is linear
// in time, so the interpolation is exact at the crossing to round-off).
Impact run_impact(Solver& s, double v_approach, bool wall, double r1, double r2) {
  auto gap = [&] {
    const std::vector<Vec3> x = s.positions();
    return wall ? x[0].x - r1 : x[1].x - x[0].x - r1 - r2;
  };
  const double dt = s.params().dt;
  double g_prev = gap(), t_in = -1.0, t_out = -1.0;
  for (int k = 1; k < 1'000'000 && t_out < 0.0; ++k) {
    s.advance(1);
    const double g = gap(), t = k * dt;
    if (g_prev >= 0.0 && g < 0.0) t_in = t - dt * g / (g - g_prev);
    if (g_prev < 0.0 && g >= 0.0) t_out = t - dt * g / (g - g_prev);
    g_prev = g;
  }
  // A few more steps of free flight so the separation speed is read after the contact.
  s.advance(3);
  const std::vector<Vec3> v = s.velocities();
  const double sep = wall ? v[0].x : v[1].x - v[0].x;
  return {sep / v_approach, t_out - t_in};
}

// Tolerance for the tests at dt = t_c / 200: the linear dashpot's force jumps by
// C v at the start and end of a contact, and the step that straddles the jump misplaces
// up to C v dt of impulse, an error in e of up to zeta omega_0 dt (0.36 % at t_c/200 for
// e = 0.5; measured worst case over the phase of the impact 0.41 %). The contact time
// error is second order (measured 4e-6). 1 % is the bound.
constexpr double kTol = 0.01;

TEST(ContactLaw, HeadOnPairRestitutionAndContactTimeAtSeveralSpeeds) {
  for (double v0 : {0.01, 0.1, 1.0, 3.0}) {
    for (double r2 : {3e-3, 2e-3}) {  // equal and unequal pairs (m_eff differs)
      SCOPED_TRACE(testing::Message() << "v0 = " << v0 << " m/s, r2 = " << r2 << " m");
      const double r1 = 3e-3;
      Params p = free_space();
      const double m_eff = sphere_mass(r1) * sphere_mass(r2) / (sphere_mass(r1) + sphere_mass(r2));
      const double t_c = analytic_contact_time(p.contact.k_n, p.contact.restitution, m_eff);
      p.dt = t_c / 200.0;
      const double gap0 = 2.37 * v0 * p.dt;  // contact starts mid-step
      Solver s(p, {particle({-r1 - gap0 / 2, 0, 0}, {v0 / 2, 0, 0}, r1),
                   particle({r2 + gap0 / 2, 0, 0}, {-v0 / 2, 0, 0}, r2)});
      const Impact im = run_impact(s, v0, false, r1, r2);
      EXPECT_NEAR(im.restitution, p.contact.restitution, kTol * p.contact.restitution);
      EXPECT_NEAR(im.duration, t_c, kTol * t_c);
    }
  }
}

TEST(ContactLaw, ParticleWallRestitutionAndContactTimeAtSeveralSpeeds) {
  // The wall's damping uses m_eff = m, so its restitution is the pair's (0.5), not the
  // 0.62 a pair damping constant would give (DESIGN.md).
  for (double v0 : {0.01, 0.1, 1.0, 3.0}) {
    SCOPED_TRACE(testing::Message() << "v0 = " << v0 << " m/s");
    const double r = 3e-3;
    Params p = free_space();
    p.walls.enabled[0] = true;  // x- wall at x = 0
    p.walls.lo = {0, -1, -1};
    p.walls.hi = {1, 1, 1};
    const double t_c = analytic_contact_time(p.contact.k_n, p.contact.restitution, sphere_mass(r));
    p.dt = t_c / 200.0;
    Solver s(p, {particle({r + 3.61 * v0 * p.dt, 0, 0}, {-v0, 0, 0}, r)});
    const Impact im = run_impact(s, v0, true, r, 0.0);
    EXPECT_NEAR(im.restitution, p.contact.restitution, kTol * p.contact.restitution);
    EXPECT_NEAR(im.duration, t_c, kTol * t_c);
  }
}

TEST(ContactLaw, RestitutionAtTheDefaultStepStaysWithinTheDashpotJumpBound) {
  // At the production step t_c / 20 a single impact's restitution depends on where in a
  // step the contact ends (the dashpot jump, see kTol): the error is bounded by about
  // zeta omega_0 dt on either side of a small mean bias. Bound used: 2 zeta omega_0 dt
  // (6.8 % for pairs, 4.8 % at walls at e = 0.5; measured worst 1.0 % and 4.1 %).
  const double r = 3e-3, v0 = 0.5;
  for (int wall = 0; wall < 2; ++wall) {
    for (int phase = 0; phase < 8; ++phase) {
      SCOPED_TRACE(testing::Message() << "wall " << wall << ", phase " << phase);
      Params p = free_space();
      p.walls.enabled[0] = wall == 1;
      p.walls.lo = {-1, -1, -1};
      p.walls.hi = {1, 1, 1};
      const double m = sphere_mass(r);
      p.dt = analytic_contact_time(p.contact.k_n, p.contact.restitution, m / 2) / 20.0;
      const double m_eff = wall ? m : m / 2;
      const double le = std::log(p.contact.restitution);
      const double zeta = -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
      const double bound = 2.0 * zeta * std::sqrt(p.contact.k_n / m_eff) * p.dt;
      const double gap0 = v0 * p.dt * (3.0 + phase / 8.0);
      std::vector<Particle> ps;
      if (wall) {
        ps = {particle({-1 + r + gap0, 0, 0}, {-v0, 0, 0}, r)};
      } else {
        ps = {particle({-r - gap0 / 2, 0, 0}, {v0 / 2, 0, 0}, r),
              particle({r + gap0 / 2, 0, 0}, {-v0 / 2, 0, 0}, r)};
      }
      Solver s(p, ps);
      auto gap = [&] {
        const std::vector<Vec3> x = s.positions();
        return wall ? x[0].x + 1 - r : x[1].x - x[0].x - 2 * r;
      };
      bool touched = false;
      for (int k = 0; k < 100000; ++k) {
        s.advance(1);
        if (gap() < 0.0) touched = true;
        if (touched && gap() > 0.0) break;
      }
      s.advance(3);
      const std::vector<Vec3> v = s.velocities();
      const double e = (wall ? v[0].x : v[1].x - v[0].x) / v0;
      EXPECT_NEAR(e, p.contact.restitution, bound * p.contact.restitution);
    }
  }
}

}  // namespace
}  // namespace cgc::dem
