// Tangential law against rigid-body answers: Coulomb sliding, the switch to rolling, and
// spheres and blocks on a slope (gravity tilted by the slope angle instead of tilting the
// floor, so the floor is the y- wall and "down the slope" is +x).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/lattice.hpp"
#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::analytic_contact_time;
using test::kG;
using test::kRadius;
using test::particle;
using test::sphere_mass;

// Only the floor (y = 0), gravity tilted by `slope` [rad], the default step t_c / 20.
Params floor_params(double slope) {
  Params p;
  for (bool& on : p.walls.enabled) on = false;
  p.walls.enabled[2] = true;
  p.walls.lo = {-10, 0, -10};
  p.walls.hi = {10, 10, 10};
  p.gravity = {kG * std::sin(slope), -kG * std::cos(slope), 0.0};
  const double m = sphere_mass(kRadius);
  p.dt = analytic_contact_time(p.contact.k_n, p.contact.restitution, m / 2) / 20.0;
  return p;
}

// A sphere resting on the floor at its equilibrium overlap m g cos(slope) / k_n.
Particle resting(double x, double z, const Params& p, Vec3 v = {}) {
  const double m = sphere_mass(kRadius);
  return particle({x, kRadius + p.gravity.y * m / p.contact.k_n, z}, v);
}

TEST(Friction, SlidingSphereRollsAtFiveSeventhsOfV0AtTheAnalyticTime) {
  // A sphere thrown along the floor with no spin slides: the spring saturates in one step
  // (k_t v0 dt = 0.03 N >> mu m g = 1.1e-4 N), so kinetic friction mu m g decelerates it
  // (dv/dt = -mu g) and spins it up (I dw/dt = mu m g r, I = 2/5 m r^2) until the contact
  // point stops: v = 5/7 v0 at t = 2 v0 / (7 mu g). Then it rolls on at 5/7 v0 (no
  // rolling resistance in the model).
  // Tolerances: the lever arm is r - delta/2, not r (delta / r = 4e-5, changing t by
  // 1e-5 relative); the slip is linear in t while sliding, so its zero crossing is
  // interpolated exactly; the stick transient (tangential oscillator at omega_0, damped)
  // moves v by ~mu g / omega_0 = 1e-4 m/s. Bounds: 0.2 % on the time, 0.1 % on the speed.
  for (double v0 : {0.2, 1.0}) {
    SCOPED_TRACE(testing::Message() << "v0 = " << v0 << " m/s");
    Params p = floor_params(0.0);
    const double mu = p.contact.friction;
    Solver s(p, {resting(0.0, 0.0, p, {v0, 0, 0})});
    // Contact-point slip along x: v_x + r w_z (w_z < 0 when rolling towards +x).
    auto slip = [&] { return s.velocities()[0].x + kRadius * s.angular_velocities()[0].z; };
    const double t_roll = 2.0 * v0 / (7.0 * mu * kG);
    double prev = slip(), t_stick = -1.0;
    for (Tick k = 1; k * p.dt < 2.0 * t_roll; ++k) {
      s.advance(1);
      const double now = slip();
      if (t_stick < 0.0 && now <= 0.0) t_stick = (k - now / (now - prev)) * p.dt;
      prev = now;
    }
    EXPECT_NEAR(t_stick, t_roll, 2e-3 * t_roll);
    EXPECT_NEAR(s.velocities()[0].x, 5.0 / 7.0 * v0, 1e-3 * v0);
    EXPECT_NEAR(-s.angular_velocities()[0].z * kRadius, 5.0 / 7.0 * v0, 1e-3 * v0);
  }
}

TEST(Friction, SphereBelowFrictionAngleRollsWithoutSlipping) {
  // A free sphere cannot stay at rest on a slope without rolling resistance: below the
  // rolling limit tan(a) < 7/2 mu it rolls without slipping, x'' = 5/7 g sin(a) (the
  // static friction needed, 2/7 m g sin a, is below mu m g cos a). Here a = 4 deg <
  // atan(mu) = 5.7 deg. The spring builds up from zero in ~1/omega_0 = 1e-4 s and its
  // oscillation moves v by ~(2/7) g sin a / omega_0 = 2e-5 m/s against v = 0.1 m/s at
  // 0.2 s: bound 0.5 % on the acceleration, slip below 1e-3 of the speed.
  const double a = 4.0 * std::numbers::pi / 180.0;
  Params p = floor_params(a);
  Solver s(p, {resting(0.0, 0.0, p)});
  const Tick steps = static_cast<Tick>(0.2 / p.dt);
  s.advance(steps);
  const double t = static_cast<double>(steps) * p.dt;
  const double v = s.velocities()[0].x;
  EXPECT_NEAR(v / t, 5.0 / 7.0 * kG * std::sin(a), 5e-3 * 5.0 / 7.0 * kG * std::sin(a));
  EXPECT_LT(std::fabs(v + kRadius * s.angular_velocities()[0].z), 1e-3 * v);
}

TEST(Friction, NonRotatingStackBelowFrictionAngleStaysAtRestAcrossRebuilds) {
  // With spin frozen spheres are blocks: below the friction angle the tangential springs
  // hold them. A stack of two (B resting on top of A, A on the floor) tests both kinds of
  // spring: A's wall spring (kept per particle) and the A-B pair spring (kept per pair
  // and carried over each rebuild). Each holds at a stretch of ~m g sin a / k_t = 3e-8 m.
  // A third particle flies past far away at 10 m/s so the neighbour list is rebuilt
  // (and the particles re-sorted) every few steps: a rebuild that lost the pair spring
  // would let B slip ~3e-8 m again each time and, the contact normal tilting as it
  // goes, slide off A. Bound: 1e-6 m on both, 30x the stretch.
  const double a = 4.0 * std::numbers::pi / 180.0;
  Params p = floor_params(a);
  p.rotation = false;
  const double m = sphere_mass(kRadius);
  const double load = -p.gravity.y * m / p.contact.k_n;  // one weight's overlap [m]
  const Particle bottom = particle({0.0, kRadius - 2.0 * load, 0.0});
  const Particle top = particle({0.0, bottom.position.y + 2.0 * kRadius - load, 0.0});
  Solver s(p, {bottom, top, particle({0.05, 0.6, -1.0}, {0, 0, 10.0})});
  const std::vector<Vec3> x0 = s.positions();
  const std::size_t builds0 = s.neighbour_builds();
  s.advance(static_cast<Tick>(0.3 / p.dt));
  EXPECT_GT(s.neighbour_builds() - builds0, 1000u);
  const std::vector<Vec3> x = s.positions();
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(std::fabs(x[i].x - x0[i].x), 1e-6) << "sphere " << i;
    EXPECT_LT(std::fabs(s.velocities()[i].x), 1e-5) << "sphere " << i;
  }
}

// A 3 x 3 raft of touching spheres resting on the floor, particles 0..8.
std::vector<Particle> raft(const Params& p) {
  std::vector<Particle> ps;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) ps.push_back(resting(2.0 * kRadius * i, 2.0 * kRadius * k, p));
  return ps;
}

TEST(Friction, NonRotatingBlockAboveFrictionAngleSlidesAtKineticFriction) {
  // A block (spin frozen) above the friction angle slides at g (sin a - mu cos a),
  // a = 10 deg > atan(mu). The raft's grains move together, so their mutual contacts
  // carry no load. Bound 0.2 %: the only error is the initial spring transient (~1e-4 s
  // of a 0.2 s run).
  const double a = 10.0 * std::numbers::pi / 180.0;
  Params p = floor_params(a);
  p.rotation = false;
  Solver s(p, raft(p));
  const Tick steps = static_cast<Tick>(0.2 / p.dt);
  s.advance(steps);
  const double t = static_cast<double>(steps) * p.dt;
  const double expected = kG * (std::sin(a) - p.contact.friction * std::cos(a));
  for (const Vec3& v : s.velocities()) EXPECT_NEAR(v.x / t, expected, 2e-3 * expected);
}

TEST(Friction, RaftAboveRollingLimitSlidesAndSpinsUp) {
  // Free spheres above the rolling limit tan(a) > 7/2 mu (a = 25 deg > 19.3 deg) cannot
  // reach rolling: they slide for ever, the centre at g (sin a - mu cos a) (the rolling
  // answer, 5/7 g sin a, does not apply), the spin growing at 5 mu g cos a / (2 r).
  // Bound 0.2 % as above.
  const double a = 25.0 * std::numbers::pi / 180.0;
  Params p = floor_params(a);
  Solver s(p, raft(p));
  const Tick steps = static_cast<Tick>(0.2 / p.dt);
  s.advance(steps);
  const double t = static_cast<double>(steps) * p.dt;
  const double mu = p.contact.friction;
  const double acc = kG * (std::sin(a) - mu * std::cos(a));
  const double spin = 5.0 * mu * kG * std::cos(a) / (2.0 * kRadius);
  const std::vector<Vec3> v = s.velocities(), w = s.angular_velocities();
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_NEAR(v[i].x / t, acc, 2e-3 * acc);
    EXPECT_NEAR(-w[i].z / t, spin, 2e-3 * spin);
  }
}

// At zero friction the solver runs without tangential history or contact torques
// (solver.cpp, EngineFor<Law, false>). Against the full law at a friction of 1e-300: its
// tangential forces (below 1e-300 of the normal ones) and torques are far below the last
// bit of every force and spin they add to, so the full law must give the same positions
// and velocities to the bit; the spins differ only by those torques.
TEST(Friction, AtZeroFrictionTheSolverWithoutHistoryMatchesTheFullLaw) {
  // 512 spinning grains of 6 mm thrown about a 5 cm box with its six walls under gravity,
  // 3,000 steps at t_c / 20 (about 11 collisions a grain).
  const double box = 0.05;
  LatticeSpec lattice;
  lattice.hi = {box, box, box};
  lattice.spacing = 2.04 * kRadius;
  test::Lcg rng{5};
  std::vector<Particle> ps;
  for (const Vec3& x : lattice_positions(lattice))
    ps.push_back(particle(x, {0.7 * rng.next(), 0.7 * rng.next(), 0.7 * rng.next()}, kRadius,
                          {200 * rng.next(), 200 * rng.next(), 200 * rng.next()}));
  Params p;
  p.walls.hi = {box, box, box};
  const double m = sphere_mass(kRadius);
  p.dt = analytic_contact_time(p.contact.k_n, p.contact.restitution, m / 2) / 20.0;
  p.contact.friction = 0.0;
  Solver frictionless(p, ps);
  p.contact.friction = 1e-300;
  Solver full(p, ps);
  frictionless.advance(3000);
  full.advance(3000);
  EXPECT_GT(frictionless.diagnostics().mean_contacts, 0.05);  // collisional, not free flight
  const std::vector<Vec3> x0 = frictionless.positions(), x1 = full.positions();
  const std::vector<Vec3> v0 = frictionless.velocities(), v1 = full.velocities();
  const std::vector<Vec3> w0 = frictionless.angular_velocities(), w1 = full.angular_velocities();
  int moved = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(x0[i][a], x1[i][a]) << "particle " << i;
      ASSERT_EQ(v0[i][a], v1[i][a]) << "particle " << i;
      EXPECT_EQ(w0[i][a], ps[i].angular_velocity[a]);  // no torque without friction
      EXPECT_NEAR(w1[i][a], ps[i].angular_velocity[a], 1e-250);
    }
    moved += norm(v0[i] - ps[i].velocity) > 0.05 ? 1 : 0;
  }
  EXPECT_GT(moved, 256);  // most grains were deflected by contacts or walls
  for (const Solver::Spring& sp : frictionless.springs()) EXPECT_EQ(norm(sp.xi), 0.0);
}

}  // namespace
}  // namespace cgc::dem
