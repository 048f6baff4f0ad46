// The paper's bed-filling procedure (PAPER.md §4) and its settled 6 mm bed: 10,374
// grains created on a lattice at the top of the 0.1 x 0.3 x 0.1 m box fall under gravity
// until settled.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "core/lattice.hpp"
#include "dem/bed.hpp"
#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::particle;

TEST(Bed, AGrainSpinningAloneOnTheFloorDoesNotKeepTheBedFromSettling) {
  // The linear law has no twisting resistance: a grain on the floor spinning about the
  // floor's normal has no slip at its contact point, which lies on the spin axis, so it
  // keeps its spin for ever. The spin moves nothing; the settle must end. With its spin
  // energy counted (rim speed 0.15 m/s, i.e. 0.067 m/s rms over the two grains) it never
  // would: the 6 mm settle of seed 3 ran its whole 3 s so, with one grain spinning on the
  // floor at 67 rad/s and every other one still.
  Params p;
  p.walls.lo = {0, 0, 0};
  p.walls.hi = {0.1, 0.3, 0.1};
  const double r = test::kRadius, spin = 50.0;
  const std::vector<Particle> ps = {particle({0.05, r, 0.05}, {}, r, {0, spin, 0}),
                                    particle({0.02, r, 0.02}, {}, r)};
  p.dt = default_time_step(p, ps);
  Solver s(p, ps);
  SettleCriteria settled;
  settled.rms_speed = 1e-3;
  settled.check_interval = 200;
  settled.max_steps = static_cast<Tick>(0.5 / p.dt);
  const SettleResult res = settle(s, settled);
  ASSERT_TRUE(res.settled) << "rms speed " << res.rms_speed << " m/s after " << res.steps << " steps";
  // Both start at rest on the floor, so they settle at the first check that sees the
  // bounce of their first contact (its overlap is m g / k_n = 1.1e-7 m) damped.
  EXPECT_LE(res.steps, 5 * settled.check_interval);
  // And the spin is still there: the case this test is about is real.
  const std::vector<Vec3> w = s.angular_velocities();
  EXPECT_NEAR(w[0].y, spin, 1e-9 * spin);
  EXPECT_NEAR(std::hypot(w[0].x, w[0].z), 0.0, 1e-9 * spin);
}

TEST(Bed, SettledSixMillimetreBedMatchesThePaper) {
  // Lattice: 16 x 16 per layer at 6.25 mm (0.25 mm gaps), filled from the top down,
  // with a 0.1 mm jitter (seeded) so the bed does not crystallise.
  LatticeSpec lattice;
  lattice.lo = {0, 0, 0};
  lattice.hi = {0.1, 0.3, 0.1};
  lattice.spacing = 0.1 / 16;
  lattice.count = 10374;
  lattice.jitter = 1e-4;
  lattice.seed = 1;
  std::vector<Particle> ps;
  for (const Vec3& x : lattice_positions(lattice)) ps.push_back(particle(x, {}, 3e-3));
  Params p;  // Table 1: k = 1e4 N/m, e = 0.5, mu = 0.1, rho = 1000 kg/m^3
  p.walls.lo = lattice.lo;
  p.walls.hi = lattice.hi;
  p.dt = default_time_step(p, ps);
  Solver s(p, ps);

  // Settled: rms speed below 1 mm/s, i.e. translational kinetic energy below 5.9e-7 J (of a
  // potential energy drop of ~1.2 J); measured: reached after 0.41 s of simulated time.
  SettleCriteria settled;
  settled.rms_speed = 1e-3;
  settled.check_interval = 500;
  settled.max_steps = static_cast<Tick>(1.5 / p.dt);
  const auto start = std::chrono::steady_clock::now();
  const SettleResult res = settle(s, settled);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(res.settled) << "rms speed " << res.rms_speed << " m/s after " << res.steps << " steps";

  const BedSummary bed = measure_bed(s);
  std::printf("[ settled 6 mm bed ] %zu grains, %.3f s simulated in %.1f s wall: height %.4f m, "
              "bulk packing %.4f, %.2f contacts per grain, max overlap %.2e d\n",
              bed.particles, static_cast<double>(res.steps) * p.dt, wall, bed.bed_height,
              bed.bulk_packing, bed.mean_contacts, bed.max_overlap_ratio);
  // The window for the bulk packing (paper: 0.587 for 6 mm).
  EXPECT_GT(bed.bulk_packing, 0.58);
  EXPECT_LT(bed.bulk_packing, 0.63);
  // The height and the packing are tied by H = V_p / (A phi): the packing window maps
  // to H in [0.1862, 0.2023] m, i.e. 0.2 m within -7 % / +1 %. Tolerance: that window.
  const double volume = 10374 * 4.0 / 3.0 * std::numbers::pi * 27e-9;
  EXPECT_NEAR(bed.particle_volume, volume, 1e-12);
  EXPECT_GT(bed.bed_height, volume / (0.01 * 0.63));
  EXPECT_LT(bed.bed_height, volume / (0.01 * 0.58));
  // A random packing of frictional spheres has 4 to 6 contacts per grain (Silbert et
  // al. 2002: 4.5 to 6 for mu 1 to 0; a free surface and walls lower it); the k of the
  // paper keeps overlaps small (weight of a 0.2 m column: ~4e-6 m at the floor, ~1e-3 d).
  EXPECT_GT(bed.mean_contacts, 4.0);
  EXPECT_LT(bed.mean_contacts, 6.5);
  EXPECT_LT(bed.max_overlap_ratio, 0.01);
}

TEST(Bed, SurfaceHeightIsTheMeanColumnTop) {
  // Two columns (box 2 diameters wide in x, one in z): tops at 0.010 and 0.020 m; a
  // lower grain under the first column does not count; the mean is 0.015 m.
  Walls box;
  box.lo = {0, 0, 0};
  box.hi = {0.002, 0.1, 0.001};
  const std::vector<Vec3> x = {{0.0005, 0.0095, 0.0005}, {0.0015, 0.0195, 0.0005},
                               {0.0005, 0.0005, 0.0005}};
  const std::vector<double> r = {0.0005, 0.0005, 0.0005};
  EXPECT_NEAR(surface_height(x, r, box, 0.001), 0.015, 1e-15);
}

}  // namespace
}  // namespace cgc::dem
