// The LAMMPS engine (dem_service/lammps/engine.hpp) against the closed forms of the linear
// spring-dashpot law and against dem_core, run on as many MPI ranks as mpirun gives (ctest
// runs it on 1 and on 2). Rank 0 runs the tests; the other ranks follow its engine calls.
//
// The references are computed here: zeta = -ln e / sqrt(pi^2 + ln^2 e), t_c = pi /
// (omega_0 sqrt(1 - zeta^2)), omega_0 = sqrt(k_n / m_eff), m_eff = m/2 for a pair and m at
// a wall (the law of PAPER.md §2, DESIGN.md "Stability facts").
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "core/sphere.hpp"
#include "dem/solver.hpp"
#include "engine.hpp"

namespace cgc::test {
namespace {

cgc::dem_lammps::Engine* g_engine = nullptr;

constexpr double kR = 0.003, kRho = 1000.0, kKn = 1.0e4, kE = 0.5;

double mass() { return sphere_mass(kRho, kR); }
double zeta() {
  const double le = std::log(kE);
  return -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
}
double contact_time(double m_eff) {
  return std::numbers::pi / (std::sqrt(kKn / m_eff) * std::sqrt(1.0 - zeta() * zeta()));
}

dem::Params params(double dt, bool gravity) {
  dem::Params p;
  p.gravity = gravity ? Vec3{0.0, -9.81, 0.0} : Vec3{};
  p.contact.k_n = kKn;
  p.contact.restitution = kE;
  p.walls.lo = {0.0, 0.0, 0.0};
  p.walls.hi = {0.2, 0.1, 0.1};
  p.dt = dt;
  return p;
}

/// One head-on impact: the measured restitution (separation speed / approach speed, read in
/// free flight after the contact) and contact time (between the zero crossings of the gap,
/// interpolated linearly between the steps that bracket them).
struct Impact {
  double restitution = 0.0, contact_time = 0.0;
};

/// `pair`: two spheres meeting head-on along x at the middle of the box (where two ranks
/// split it); else one sphere hitting the floor (y = 0). Approach speed 0.2 m/s; the
/// contact starts `phase` steps after t = 0 (0: on a step). `chunk` steps per advance
/// (> 1 for a fine step: then only the restitution is read).
template <typename Model>
Impact impact(Model& model, bool pair, double dt, double phase, int chunk = 1) {
  const double v0 = 0.2, gap = phase * v0 * dt;
  std::vector<dem::Particle> ps;
  if (pair) {
    ps.push_back({{0.1 - kR - 0.5 * gap, 0.05, 0.05}, {0.5 * v0, 0.0, 0.0}, {}, kR, kRho});
    ps.push_back({{0.1 + kR + 0.5 * gap, 0.05, 0.05}, {-0.5 * v0, 0.0, 0.0}, {}, kR, kRho});
  } else {
    ps.push_back({{0.1, kR + gap, 0.05}, {0.0, -v0, 0.0}, {}, kR, kRho});
  }
  model.setup(params(dt, false), ps);
  auto separation = [&] {  // the gap between surfaces [m]
    const auto& x = model.positions();
    return pair ? x[1].x - x[0].x - 2.0 * kR : x[0].y - kR;
  };
  double t_in = -1.0, t_out = -1.0, prev = separation();
  for (int step = chunk; step < 100000 && t_out < 0.0; step += chunk) {
    model.advance(chunk);
    const double now = separation(), t = step * dt, h = chunk * dt;
    if (prev >= 0.0 && now < 0.0) t_in = t - h * now / (now - prev);
    if (prev < 0.0 && now >= 0.0) t_out = t - h * now / (now - prev);
    prev = now;
  }
  EXPECT_GE(t_in, 0.0);
  EXPECT_GT(t_out, t_in);
  model.advance(3);  // free flight: the speed is the separation speed
  const auto& v = model.velocities();
  return {(pair ? v[1].x - v[0].x : v[0].y) / v0, t_out - t_in};
}

/// The engine with the calls impact() makes.
struct LammpsModel {
  dem_lammps::Engine& e;
  void setup(const dem::Params& p, const std::vector<dem::Particle>& ps) {
    e.setup(p, ps);
    e.gather();
  }
  void advance(int n) {
    e.advance(n);
    e.gather();
  }
  const std::vector<Vec3>& positions() const { return e.positions(); }
  const std::vector<Vec3>& velocities() const { return e.velocities(); }
};

/// dem_core's solver with the same calls, for the side-by-side figures.
struct NativeModel {
  std::unique_ptr<dem::Solver> s;
  std::vector<Vec3> x, v;
  void setup(const dem::Params& p, const std::vector<dem::Particle>& ps) {
    s = std::make_unique<dem::Solver>(p, ps);
    x = s->positions();
    v = s->velocities();
  }
  void advance(int n) {
    s->advance(n);
    x = s->positions();
    v = s->velocities();
  }
  const std::vector<Vec3>& positions() const { return x; }
  const std::vector<Vec3>& velocities() const { return v; }
};

// Restitution and contact time of a pair (m_eff = m/2) and at a wall (m_eff = m), held to
// the bounds dem_core's own tests use (tests/dem/test_contact.cpp), which LAMMPS' law meets
// too:
// - at dt = t_c/200 (resolved), restitution within 1% of e (the dashpot's force jumps by
//   C v at the start and end of a contact, and the step that straddles a jump misplaces up
//   to C v dt of impulse: zeta omega_0 dt = 0.36% here), and of dem_core's within 1%;
// - at the service's step t_c/20 of a pair, over 8 phases of the contact against the step
//   grid, within 2 zeta omega_0 dt (6.8% for a pair, 4.8% at a wall): LAMMPS' dashpot sees
//   the half-step velocity, one more error of first order in dt inside the same bound;
// - the contact time, from the gap's zero crossings interpolated between steps (an error
//   of first order in dt inside the contact), within 3% at t_c/20 and, extrapolated to
//   dt -> 0 from t_c/20 and t_c/40 (2 t(dt/2) - t(dt)), within 0.5%.
void check_impact(bool pair) {
  dem_lammps::Engine& e = *g_engine;
  const double m_eff = pair ? 0.5 * mass() : mass();
  const double t_c = contact_time(m_eff);
  const double dt = contact_time(0.5 * mass()) / 20.0;  // the service's step: t_c/20 of a pair
  const std::string what = pair ? "pair_" : "wall_";
  LammpsModel lmp{e};
  NativeModel native;

  const double fine = t_c / 200.0;
  const Impact r = impact(lmp, pair, fine, 2.37, 10), rn = impact(native, pair, fine, 2.37, 10);
  testing::Test::RecordProperty(what + "restitution_lammps_tc200", std::to_string(r.restitution));
  testing::Test::RecordProperty(what + "restitution_native_tc200", std::to_string(rn.restitution));
  EXPECT_NEAR(r.restitution, kE, 0.01 * kE);
  EXPECT_NEAR(r.restitution, rn.restitution, 0.01 * kE);

  const double bound = 2.0 * zeta() * std::sqrt(kKn / m_eff) * dt;
  double worst = 0.0;
  for (int phase = 0; phase < 8; ++phase) {
    const Impact a = impact(lmp, pair, dt, 3.0 + phase / 8.0);
    worst = std::max(worst, std::fabs(a.restitution - kE) / kE);
    EXPECT_NEAR(a.restitution, kE, bound * kE) << "phase " << phase;
  }
  testing::Test::RecordProperty(what + "restitution_worst_error_tc20", std::to_string(worst));

  const Impact a = impact(lmp, pair, dt, 0.5), b = impact(lmp, pair, 0.5 * dt, 0.5);
  const double t_extrapolated = 2.0 * b.contact_time - a.contact_time;
  testing::Test::RecordProperty(what + "contact_time_lammps", std::to_string(a.contact_time));
  testing::Test::RecordProperty(what + "contact_time_extrapolated", std::to_string(t_extrapolated));
  testing::Test::RecordProperty(what + "contact_time_analytic", std::to_string(t_c));
  std::printf("%s: e = %.5f at t_c/200 (native %.5f), worst %.2f%% off at t_c/20 over 8 phases (bound %.2f%%); "
              "t_c = %.5e s at t_c/20, %.5e extrapolated, analytic %.5e\n",
              pair ? "pair" : "wall", r.restitution, rn.restitution, 100 * worst, 100 * bound, a.contact_time,
              t_extrapolated, t_c);
  EXPECT_NEAR(a.contact_time, t_c, 0.03 * t_c);
  EXPECT_NEAR(t_extrapolated, t_c, 0.005 * t_c);
}

TEST(LammpsEngine, PairRestitutionAndContactTimeFollowTheLaw) { check_impact(true); }
TEST(LammpsEngine, WallRestitutionAndContactTimeFollowTheLaw) { check_impact(false); }

// The ids: every particle gets its own external force through fix external and comes back
// in id order, wherever it is. 64 particles on a lattice, not touching, all moving at
// 3 m/s along x (x walls open: the domain shrink-wraps), so that on two ranks they cross
// from one sub-domain into the other. No gravity, no contacts: under a constant force F_i
// velocity Verlet is exact, v_i(t) = v0 + F_i t / m_i and x_i(t) = x0 + v0 t + F_i t^2 / (2 m_i),
// to round-off (1e-12 relative of the largest term).
TEST(LammpsEngine, ForcesGoToTheirParticlesAndStatesComeBackInIdOrder) {
  dem_lammps::Engine& e = *g_engine;
  dem::Params p = params(1.0e-4, false);
  p.walls.enabled[0] = p.walls.enabled[1] = false;
  std::vector<dem::Particle> ps;
  std::vector<Vec3> force;
  for (int k = 0; k < 64; ++k) {
    const Vec3 x0{0.02 + 0.012 * (k % 4), 0.02 + 0.012 * ((k / 4) % 4), 0.02 + 0.012 * (k / 16)};
    ps.push_back({x0, {3.0, 0.0, 0.0}, {}, kR, kRho});
    force.push_back({1e-5 * (k + 1), -2e-5 * (k % 7), 3e-6 * (k % 5)});
  }
  e.setup(p, ps);
  e.set_external_forces(force);
  const int steps = 200;  // 0.02 s: 6 cm along x, across the middle
  e.advance(steps / 2);
  e.advance(steps / 2);  // two advances: the force held across them
  e.gather();
  const double t = steps * p.dt, m = mass();
  ASSERT_EQ(e.positions().size(), ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Vec3 a = force[i] * (1.0 / m);
    const Vec3 v = ps[i].velocity + a * t, x = ps[i].position + ps[i].velocity * t + a * (0.5 * t * t);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(e.velocities()[i][k], v[k], 1e-12 * 3.0) << "particle " << i << " axis " << k;
      EXPECT_NEAR(e.positions()[i][k], x[k], 1e-12 * 0.2) << "particle " << i << " axis " << k;
    }
  }
  EXPECT_EQ(e.steps_done(), steps);
  const dem::Diagnostics d = e.diagnostics();
  EXPECT_EQ(d.mean_contacts, 0.0);
}

// What the engine cannot run is refused naming the scene key, before LAMMPS sees it.
TEST(LammpsEngine, RefusesWhatItCannotRun) {
  std::vector<dem::Particle> ps = {{{0.05, 0.05, 0.05}, {}, {}, kR, kRho}, {{0.1, 0.05, 0.05}, {}, {}, 2 * kR, kRho}};
  try {
    dem_lammps::Engine::check(params(1e-5, true), ps);
    FAIL() << "two sizes accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "particles");
  }
  ps.pop_back();
  dem::Params p = params(1e-5, true);
  p.sleep.enabled = true;
  try {
    dem_lammps::Engine::check(p, ps);
    FAIL() << "sleep accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "run.skip.sleep");
  }
}

}  // namespace
}  // namespace cgc::test

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int code = 0;
  {
    cgc::dem_lammps::Engine engine(MPI_COMM_WORLD);
    if (engine.leader()) {
      testing::InitGoogleTest(&argc, argv);
      cgc::test::g_engine = &engine;
      code = RUN_ALL_TESTS();
      engine.stop();
    } else {
      engine.follow();
    }
  }
  MPI_Finalize();
  return code;
}
