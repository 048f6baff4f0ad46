// Invariants: energy with elastic frictionless contacts, and linear and angular momentum
// of a free cluster (every pair force is computed once and applied with both signs, and
// the mid-overlap lever arms r_i - delta/2 + r_j - delta/2 add up to the centre
// distance, so pair torques balance the moment of the pair forces exactly).
#include <gtest/gtest.h>

#include <cmath>

#include "core/lattice.hpp"
#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::analytic_contact_time;
using test::kG;
using test::Lcg;
using test::particle;
using test::sphere_mass;

TEST(Conservation, ElasticFrictionlessDenseBoxConservesEnergy) {
  // 512 grains of 6 mm on a lattice at packing 0.49 in a 5 cm box with its six walls,
  // gravity on, random velocities (0.2 m/s rms per axis) and spins; e = 1, mu = 0.
  // E = kinetic (+ rotational) + k delta^2 / 2 over pair and wall contacts + m g y, all
  // computed here from the public state (O(N^2) overlaps).
  // Step: velocity Verlet's energy error is bounded per contact but each contact that
  // opens or closes inside a step leaves an O((omega dt)^2) fraction of its energy
  // behind, and these add up as a random walk (measured: 1.3e-3 of the kinetic energy
  // over 1e5 steps at t_c / 20). The 1e-6 over 1e5 steps needs omega dt ~ 3e-3,
  // so this test runs at t_c / 1000 (measured 2.2e-7 of the initial kinetic energy).
  // The bound is taken relative to the initial kinetic energy, not to the total: the
  // total is dominated by m g y (10x larger here), which would hide errors.
  const double r = 3e-3, box = 0.05;
  LatticeSpec lattice;
  lattice.hi = {box, box, box};
  lattice.spacing = 2.04 * r;
  const std::vector<Vec3> points = lattice_positions(lattice);
  ASSERT_EQ(points.size(), 512u);
  Lcg rng{42};
  std::vector<Particle> ps;
  for (const Vec3& x : points)
    ps.push_back(particle(x, {0.7 * rng.next(), 0.7 * rng.next(), 0.7 * rng.next()}, r,
                          {200 * rng.next(), 200 * rng.next(), 200 * rng.next()}));
  Params p;
  p.walls.lo = {0, 0, 0};
  p.walls.hi = {box, box, box};
  p.contact.restitution = 1.0;
  p.contact.friction = 0.0;
  const double m = sphere_mass(r);
  p.dt = analytic_contact_time(p.contact.k_n, 1.0, m / 2) / 1000.0;
  Solver s(p, ps);

  auto energies = [&](double& kinetic) { return test::box_energy(s, p.contact.k_n, box, kG, kinetic); };
  double k0 = 0.0;
  const double e0 = energies(k0);
  double worst = 0.0, k = 0.0;
  for (int chunk = 0; chunk < 20; ++chunk) {
    s.advance(5000);
    worst = std::max(worst, std::fabs(energies(k) - e0));
  }
  EXPECT_EQ(s.steps_done(), 100000);
  EXPECT_LT(worst / k0, 1e-6);
  // The gas stayed dense and collisional: a run without contacts conserves trivially.
  EXPECT_GT(s.diagnostics().mean_contacts, 0.05);
  // The solver's own kinetic energy agrees with the one formed here (sums differ only
  // in order: 1e-12 relative).
  EXPECT_NEAR(s.diagnostics().kinetic_energy, k, 1e-12 * k);
}

TEST(Conservation, FreeClusterConservesLinearAndAngularMomentum) {
  // A dense cluster in free space (no walls, no gravity), with friction and damping on so
  // that tangential forces and torques are active. Pair forces cancel exactly in
  // exact arithmetic; in floating point, m v changes by round-off each step: the bound
  // 1e-12 of sum m |v| allows ~sqrt(N steps) = 300 ulps of drift (the check still fails
  // for a one-sided force, which changes P by its impulse, O(1)).
  const double r = 3e-3;
  LatticeSpec lattice;
  lattice.hi = {0.04, 0.04, 0.04};
  lattice.spacing = 1.99 * r;  // slightly overlapping: the cluster springs apart
  lattice.jitter = 0.02 * r;
  lattice.seed = 7;
  Lcg rng{9};
  std::vector<Particle> ps;
  for (const Vec3& x : lattice_positions(lattice))
    ps.push_back(particle(x, {0.2 * rng.next(), 0.2 * rng.next(), 0.2 * rng.next()}, r,
                          {300 * rng.next(), 300 * rng.next(), 300 * rng.next()}));
  Params p = test::free_space();
  const double m = sphere_mass(r), inertia = 0.4 * m * r * r;
  p.dt = analytic_contact_time(p.contact.k_n, p.contact.restitution, m / 2) / 20.0;
  Solver s(p, ps);
  auto momenta = [&](Vec3& lin, Vec3& ang, double& scale_p, double& scale_l) {
    const std::vector<Vec3> x = s.positions(), v = s.velocities(), w = s.angular_velocities();
    lin = ang = Vec3{};
    scale_p = scale_l = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      lin += m * v[i];
      ang += m * cross(x[i], v[i]) + inertia * w[i];
      scale_p += m * norm(v[i]);
      scale_l += m * norm(x[i]) * norm(v[i]) + inertia * norm(w[i]);
    }
  };
  Vec3 p0, l0, p1, l1;
  double sp, sl, sp1, sl1;
  momenta(p0, l0, sp, sl);
  s.advance(10000);
  momenta(p1, l1, sp1, sl1);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(p1[a], p0[a], 1e-12 * sp);
    EXPECT_NEAR(l1[a], l0[a], 1e-12 * sl);
  }
  // The cluster did interact (overlaps sprang it apart, friction changed the spins).
  EXPECT_GT(std::fabs(sl1 - sl), 1e-3 * sl);
  EXPECT_GT(std::fabs(sp1 - sp), 1e-3 * sp);
}

TEST(Conservation, ABigGrainAmongSmallOnesConservesEnergyOnOneAndTwoThreads) {
  // One grain of 8 mm radius at the centre of a 3 cm box of 1 mm grains (a lattice at
  // spacing 2.04 r, the points within R + 1.02 r of the centre left out), all with random
  // velocities (0.2 m/s rms per axis), e = 1, mu = 0, the six walls, no gravity. 264 small
  // grains lie within R + r + skin of the big one (skin 0.1 x its diameter): more listed
  // pairs than a batch of the force pass holds (128), so the big grain's row (it is first
  // in its cell, which holds the whole box) goes through the pass for long rows
  // (walk_row; its 264 listed pairs seen with a print, not committed).
  // A pair that pass dropped or counted twice would leave its overlap energy (k delta^2 / 2,
  // computed here over every pair, O(N^2)) unbalanced by the motion: O(1) of the kinetic
  // energy, not the bound below.
  // Step t_c / 200 of two small grains: the error of velocity Verlet per contact that opens
  // or closes in a step goes as (omega dt)^2, 100 times below the t_c / 20 of the
  // settle, whose 1.3e-3 over 1e5 steps (measured for the test above) scales to about
  // 1e-5 here over 1e4 steps of five times the grains (a random walk: sqrt(5 / 10));
  // measured 1.2e-6, bound 1e-5. With the force of the long row's pairs left off their second grain for half of
  // them (a mutation, not committed) the error was 51 times the kinetic energy.
  const double r = 1e-3, big = 8e-3, box = 0.03;
  const Vec3 centre{box / 2, box / 2, box / 2};
  LatticeSpec lattice;
  lattice.hi = {box, box, box};
  lattice.spacing = 2.04 * r;
  Lcg rng{11};
  std::vector<Particle> ps{particle(centre, {0.1, -0.05, 0.02}, big)};
  std::size_t near = 0;
  for (const Vec3& x : lattice_positions(lattice)) {
    const double d = norm(x - centre);
    if (d < big + 1.02 * r) continue;
    near += d < big + r + 0.2 * big;
    ps.push_back(particle(x, {0.7 * rng.next(), 0.7 * rng.next(), 0.7 * rng.next()}, r));
  }
  ASSERT_GT(near, 128u);
  ASSERT_GE(ps.size(), 2048u);  // enough for the solver to run threaded
  Params p = test::elastic_box(box);
  p.dt = analytic_contact_time(p.contact.k_n, 1.0, sphere_mass(r) / 2) / 200.0;

  auto energies = [&](const Solver& s, double& kinetic) {
    return test::box_energy(s, p.contact.k_n, box, 0.0, kinetic);
  };
  p.threads = 1;
  Solver one(p, ps);
  double k0 = 0.0;
  const double e0 = energies(one, k0);
  double worst = 0.0, k = 0.0;
  for (int chunk = 0; chunk < 10; ++chunk) {
    one.advance(1000);
    worst = std::max(worst, std::fabs(energies(one, k) - e0));
  }
  EXPECT_LT(worst / k0, 1e-5);
  // The big grain was hit: its velocity changed.
  const Vec3 v_big = one.velocities()[0];
  EXPECT_GT(norm(v_big - Vec3{0.1, -0.05, 0.02}), 1e-3);
  EXPECT_GT(one.diagnostics().mean_contacts, 0.05);
  // Two threads: the long row in the first of two blocks, its pairs into the second
  // evaluated first, summed in the same order.
  p.threads = 2;
  Solver two(p, ps);
  two.advance(10000);
  EXPECT_TRUE(test::same_bits(one.positions(), two.positions()));
  EXPECT_TRUE(test::same_bits(one.velocities(), two.velocities()));
}

}  // namespace
}  // namespace cgc::dem
