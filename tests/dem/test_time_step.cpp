// The time step: the default fraction of the shortest contact time, the stability bound
// and its refusal, and the step fitted to a coupling interval (choose_time_step).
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

// The InputError that choose_time_step throws, for the paper's 6 mm grains and a 1 ms
// coupling interval.
InputError choose_refusal(double time_step, double fraction) {
  const Params p;
  try {
    choose_time_step(p, {particle({0, 0, 0})}, 1e-3, time_step, fraction);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "choose_time_step accepted time_step " << time_step << ", fraction " << fraction;
  return InputError("", "");
}

TEST(ChooseTimeStep, AutomaticStepDividesTheCouplingInterval) {
  // The paper's 6 mm grains (k_n = 1e4, e = 0.5, rho = 1000): m = 1.131e-4 kg, the pair's
  // m_eff = 5.655e-5 kg, t_c = 2.419e-4 s, so t_c / 20 = 1.2097e-5 s and a 1 ms interval
  // holds 82.67 of them: 83 steps of 1e-3 / 83 = 1.2048e-5 s.
  Params p;
  p.dt = 1.0;  // ignored
  const std::vector<Particle> ps = {particle({0, 0, 0}), particle({0.1, 0, 0})};
  const double t_c =
      analytic_contact_time(p.contact.k_n, p.contact.restitution, sphere_mass(3e-3) / 2);
  EXPECT_NEAR(t_c, 2.419e-4, 1e-7);
  const StepChoice c = choose_time_step(p, ps, 1e-3, 0.0, 0.05);
  EXPECT_EQ(c.steps_per_interval, 83);
  EXPECT_EQ(c.dt, 1e-3 / 83.0);
  EXPECT_NEAR(c.contact_time, t_c, 1e-12 * t_c);
  EXPECT_EQ(c.stable_step, stable_time_step(p, ps));
  EXPECT_LE(c.dt, 0.05 * c.contact_time);
  // The lightest grain sets it: adding a 4 mm grain (t_c = 1.317e-4 s, t_c / 20 =
  // 6.58e-6 s) makes it 152 steps of 6.579e-6 s.
  std::vector<Particle> mixed = ps;
  mixed.push_back(particle({0.2, 0, 0}, {}, 2e-3));
  const double t_c2 =
      analytic_contact_time(p.contact.k_n, p.contact.restitution, sphere_mass(2e-3) / 2);
  EXPECT_EQ(choose_time_step(p, mixed, 1e-3, 0.0, 0.05).steps_per_interval,
            static_cast<Tick>(std::ceil(1e-3 / (0.05 * t_c2))));
  EXPECT_EQ(choose_time_step(p, mixed, 1e-3, 0.0, 0.05).steps_per_interval, 152);
}

TEST(ChooseTimeStep, ExplicitStepIsUsedUnchanged) {
  const StepChoice c = choose_time_step(Params{}, {particle({0, 0, 0})}, 1e-3, 1e-5, 0.05);
  EXPECT_EQ(c.dt, 1e-5);
  EXPECT_EQ(c.steps_per_interval, 100);
}

TEST(ChooseTimeStep, ExplicitStepAboveTheBoundIsRefusedWithTheNumbers) {
  const Params p;
  const std::vector<Particle> ps = {particle({0, 0, 0})};
  const double t_c = contact_time(p, sphere_mass(3e-3) / 2), bound = stable_time_step(p, ps);
  const InputError e = choose_refusal(1e-4, 0.05);
  EXPECT_EQ(e.field(), "dem.time_step");
  std::ostringstream want;
  want << "dem.time_step: 0.0001 s exceeds the stable step of a dense packing, " << bound << " s ("
       << bound / t_c << " of the contact time t_c = " << t_c << " s)";
  EXPECT_EQ(std::string(e.what()), want.str());
  // Just below the bound it is accepted (and divides 1 ms only if it is 1 ms / n).
  EXPECT_NO_THROW(choose_time_step(p, ps, 1e-3, 1e-3 / std::ceil(1e-3 / bound), 0.05));
}

TEST(ChooseTimeStep, StepThatDoesNotDivideTheIntervalIsRefused) {
  const InputError e = choose_refusal(1.3e-5, 0.05);
  EXPECT_EQ(e.field(), "coupling.interval");
  EXPECT_NE(std::string(e.what()).find("not a whole number of DEM steps"), std::string::npos)
      << e.what();
}

TEST(ChooseTimeStep, FractionAboveTheBoundIsRefused) {
  // The bound is 0.118 t_c for e = 0.5.
  const Params p;
  const std::vector<Particle> ps = {particle({0, 0, 0})};
  const double t_c = contact_time(p, sphere_mass(3e-3) / 2), bound = stable_time_step(p, ps);
  EXPECT_NO_THROW(choose_time_step(p, ps, 1e-3, 0.0, 0.11));
  const InputError e = choose_refusal(0.0, 0.2);
  EXPECT_EQ(e.field(), "dem.time_step_fraction");
  std::ostringstream want;
  want << "dem.time_step_fraction: 0.2 x t_c = " << 0.2 * t_c << " s exceeds the stable step "
       << bound << " s of a dense packing; allowed up to " << bound / t_c;
  EXPECT_EQ(std::string(e.what()), want.str());
  EXPECT_NE(want.str().find("allowed up to 0.118"), std::string::npos) << want.str();
  EXPECT_EQ(choose_refusal(0.0, 0.0).field(), "dem.time_step_fraction");
  EXPECT_EQ(choose_refusal(-1e-5, 0.05).field(), "dem.time_step");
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
  Params p = test::elastic_box(box);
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
