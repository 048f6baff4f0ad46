// The time step: the default fraction of the shortest contact time, the stability bound
// and its refusal.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "core/lattice.hpp"
#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::analytic_contact_time;
using test::particle;
using test::sphere_mass;

std::vector<Particle> mixed() {
  return {particle({0, 0, 0}, {}, 3e-3), particle({0.1, 0, 0}, {}, 1e-3),
          particle({0.2, 0, 0}, {}, 2e-3)};
}

// The bound as documented: omega dt < 2 (sqrt(1 + 4 zeta^2) - 2 zeta) with
// omega^2 = 2 * 12 * k / m_min.
double documented_bound(const ContactParams& c, double m_min) {
  const double le = std::log(c.restitution);
  const double zeta = -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
  const double k = std::max(c.k_n, 3.5 * c.k_t_ratio * c.k_n);
  return 2.0 * (std::sqrt(1.0 + 4.0 * zeta * zeta) - 2.0 * zeta) / std::sqrt(24.0 * k / m_min);
}

TEST(TimeStep, DefaultIsTwentiethOfTheLightestPairsContactTime) {
  const Params p;
  const double m_min = sphere_mass(1e-3);
  const double t_c = analytic_contact_time(p.contact.k_n, p.contact.restitution, m_min / 2);
  EXPECT_NEAR(default_time_step(p, mixed()), t_c / 20.0, 1e-12 * t_c);
  EXPECT_NEAR(default_time_step(p, mixed(), 0.1), t_c / 10.0, 1e-12 * t_c);
  EXPECT_THROW(default_time_step(p, mixed(), 0.0), InputError);
  // The paper's 6 mm grains: t_c = 2.42e-4 s, so dt = 1.21e-5 s.
  EXPECT_NEAR(default_time_step(p, {particle({0, 0, 0})}), 1.2097e-5, 1e-8);
}

TEST(TimeStep, StableBoundMatchesItsFormulaAndExceedsTheDefault) {
  const Params p;
  EXPECT_NEAR(stable_time_step(p, mixed()), documented_bound(p.contact, sphere_mass(1e-3)), 1e-15);
  // 0.118 t_c for e = 0.5: the default t_c / 20 has a margin of 2.4.
  const double ratio = stable_time_step(p, mixed()) / default_time_step(p, mixed(), 1.0);
  EXPECT_NEAR(ratio, 0.118, 0.001);
}

TEST(TimeStep, StepAboveTheBoundIsRefusedWithTheNumbers) {
  Params p = test::free_space();
  const std::vector<Particle> ps = mixed();
  const double bound = stable_time_step(p, ps);
  p.dt = 0.99 * bound;
  EXPECT_NO_THROW(Solver(p, ps));
  p.dt = 1.01 * bound;
  try {
    Solver s(p, ps);
    FAIL() << "dt above the stable bound was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "dem.time_step");
    const std::string what = e.what();
    std::ostringstream dt, b;
    dt << p.dt;
    b << bound;
    EXPECT_NE(what.find(dt.str()), std::string::npos) << what;
    EXPECT_NE(what.find(b.str()), std::string::npos) << what;
  }
  p.dt = 0.0;
  EXPECT_THROW(Solver(p, ps), InputError);
}

TEST(TimeStep, DensePackingStaysBoundedAtTheBound) {
  // A compressed, jittered lattice of 1000 grains (overlaps up to ~1 % of d) in a box,
  // elastic (e = 1, mu = 0 so the springs alone set the frequencies), run at 0.99 x the
  // bound: the energy must stay bounded. Above the stability limit the fastest mode grows
  // by a factor > 1 every step and overflows within 20000 steps (the solver then throws
  // RunError); within it, Verlet's full-step energy of a mode is distorted by up to
  // 1 / (1 - (omega dt / 2)^2), which is <= 2 here: this lattice has at most ~6 contacts
  // per grain, so omega_max dt <= sqrt(6 / 12) x 2 = 1.41. Bound: 2 x the initial energy,
  // at 10000 and 20000 steps (measured 1.6).
  const double r = 2e-3, box = 0.04;
  LatticeSpec lattice;
  lattice.hi = {box, box, box};
  lattice.spacing = 2.0 * r;
  lattice.jitter = 0.01 * r;
  lattice.seed = 11;
  std::vector<Particle> ps;
  for (const Vec3& x : lattice_positions(lattice)) ps.push_back(particle(x, {}, 1.005 * r));
  Params p;
  p.gravity = Vec3{};
  p.walls.lo = {0, 0, 0};
  p.walls.hi = {box, box, box};
  p.contact.restitution = 1.0;
  p.contact.friction = 0.0;
  p.dt = 0.99 * stable_time_step(p, ps);
  Solver s(p, ps);
  const Diagnostics d0 = s.diagnostics();
  const double e0 = d0.kinetic_energy + d0.elastic_energy;
  ASSERT_GT(d0.mean_contacts, 4.0);
  for (int half = 0; half < 2; ++half) {
    s.advance(10000);
    const Diagnostics d = s.diagnostics();
    EXPECT_LT(d.kinetic_energy + d.elastic_energy, 2.0 * e0);
  }
}

}  // namespace
}  // namespace cgc::dem
