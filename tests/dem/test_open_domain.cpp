// An open domain (Walls::remove_leaving): a particle whose centre passes the plane of an
// absent face is removed in the step it crosses, at the ballistic position (velocity Verlet
// is exact under constant acceleration), and takes no further part; the particles that
// stay carry on as if it had never been there; the count, the mass and the diagnostics
// leave it out; a checkpoint across a removal resumes bit for bit; and the thread count
// changes nothing.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <span>

#include "core/lattice.hpp"
#include "dem/bed.hpp"
#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::kG;
using test::particle;
using test::same_bits;

// A 5 x 0.2 x 5 cm box with walls on every face but the top, open and removing.
Params open_top() {
  Params p;
  p.walls.lo = {0, 0, 0};
  p.walls.hi = {0.05, 0.2, 0.05};
  p.walls.enabled[3] = false;
  p.walls.remove_leaving = true;
  p.dt = 1e-5;
  return p;
}

// The first step n whose ballistic height y0 + v0 t - g t^2 / 2 (t = n dt) exceeds `top`,
// counted independently of the solver.
Tick crossing_step(double y0, double v0, double dt, double top) {
  for (Tick n = 1;; ++n) {
    const double t = static_cast<double>(n) * dt;
    if (y0 + v0 * t - 0.5 * kG * t * t > top) return n;
  }
}

TEST(OpenDomain, ASettleLeavesOutTheParticlesThatLeft) {
  // A grain at rest on the floor, and one thrown up through the open top at 3 m/s: it
  // leaves at about 2.5 m/s and keeps that velocity in the by-id arrays. The settle must
  // count only the grain in the box (dem::settle), so it ends at the first check after
  // the crossing; counted with the one that left, the rms speed would stay near 1.8 m/s.
  const Params p = open_top();
  const double r = test::kRadius;
  Solver s(p, {particle({0.025, r, 0.025}), particle({0.025, 0.1, 0.025}, {0, 3.0, 0})});
  SettleCriteria settled;
  settled.rms_speed = 1e-3;
  settled.check_interval = 100;
  settled.max_steps = 50'000;
  const SettleResult res = settle(s, settled);
  ASSERT_EQ(s.removed().size(), 1u);
  EXPECT_TRUE(res.settled) << "rms speed " << res.rms_speed << " m/s after " << res.steps << " steps";
  const Tick n = crossing_step(0.1, 3.0, p.dt, p.walls.hi.y);
  EXPECT_EQ(res.steps, (n + settled.check_interval - 1) / settled.check_interval * settled.check_interval);
}

TEST(OpenDomain, AParticleLeavesInTheStepItCrossesAtItsBallisticPosition) {
  const Params p = open_top();
  const double y0 = 0.1, v0 = 3.0;  // reaches 0.1 + 9 / 19.62 = 0.559 m: leaves at 0.2
  Solver s(p, {particle({0.025, y0, 0.025}, {0, v0, 0}), particle({0.01, 0.05, 0.01}, {0, 0.5, 0})});
  const Tick n = crossing_step(y0, v0, p.dt, p.walls.hi.y);
  s.advance(n - 1);
  EXPECT_TRUE(s.removed().empty()) << "still below the plane after step " << n - 1;
  EXPECT_EQ(s.present(), 2u);
  s.advance(1);
  ASSERT_EQ(s.removed().size(), 1u);
  const Removal& g = s.removed()[0];
  EXPECT_EQ(g.id, 0u);
  EXPECT_EQ(g.face, 3u);
  EXPECT_EQ(g.step, n);
  const double t = static_cast<double>(n) * p.dt;
  // Velocity Verlet is exact for constant acceleration: only rounding separates them.
  EXPECT_NEAR(g.position.y, y0 + v0 * t - 0.5 * kG * t * t, 1e-12);
  EXPECT_GT(g.position.y, p.walls.hi.y);
  EXPECT_DOUBLE_EQ(g.mass, test::sphere_mass(test::kRadius));
  EXPECT_EQ(s.present(), 1u);
  EXPECT_EQ(s.size(), 2u);
  // It is held as it left, and the by-id accessors say so; the other particle flies on.
  s.advance(500);
  EXPECT_EQ(s.positions()[0].y, g.position.y);
  EXPECT_EQ(s.velocities()[0].y, g.velocity.y);
  EXPECT_EQ(s.contact_forces()[0].y, 0.0);
  EXPECT_EQ(s.removed().size(), 1u);
  // Only the particle present has kinetic energy: (1/2) m v^2 of the second one.
  const double v1 = s.velocities()[1].y;
  EXPECT_NEAR(s.diagnostics().kinetic_energy, 0.5 * test::sphere_mass(test::kRadius) * v1 * v1, 1e-15);
  EXPECT_EQ(measure_bed(s).particles, 1u);
}

TEST(OpenDomain, AClosedOrNonRemovingFaceKeepsTheParticle) {
  Params lid = open_top();
  lid.walls.enabled[3] = true;  // the lid bounces it back
  Params free = open_top();
  free.walls.remove_leaving = false;  // the plane means nothing: it flies on
  for (const Params& p : {lid, free}) {
    Solver s(p, {particle({0.025, 0.1, 0.025}, {0, 3.0, 0})});
    s.advance(20000);  // 0.2 s: past the crossing at about 0.04 s
    EXPECT_TRUE(s.removed().empty());
    EXPECT_EQ(s.present(), 1u);
    if (p.walls.enabled[3]) EXPECT_LT(s.positions()[0].y, p.walls.hi.y);
    else EXPECT_GT(s.positions()[0].y, p.walls.hi.y);
  }
}

// Grains poured into the open-top box with random upward velocities, some fast enough to
// leave: a bed with contacts, sleeping or not, losing particles while it collides.
std::vector<Particle> spray(std::size_t count) {
  LatticeSpec lattice;
  lattice.hi = {0.05, 0.1, 0.05};
  lattice.spacing = 6.3e-3;
  lattice.jitter = 1e-4;
  lattice.seed = 11;
  lattice.count = count;
  lattice.fill = LatticeFill::kBottomUp;
  std::vector<Particle> out;
  test::Lcg rng{7};
  for (const Vec3& x : lattice_positions(lattice)) {
    // The upper layers thrown up at 1 to 3 m/s: above 1.83 m/s a grain from 3 cm reaches the
    // 0.2 m top (v^2 = 2 g 0.17 m), unless a collision slows it.
    const double up = 2.0 + 2.0 * rng.next();
    out.push_back(particle(x, {0.2 * rng.next(), x.y < 0.02 ? 0.0 : up, 0.2 * rng.next()}));
  }
  return out;
}

TEST(OpenDomain, TheParticlesLeftCarryOnAndTheMassOutAddsUp) {
  Params p = open_top();
  p.dt = default_time_step(p, spray(1));
  const std::vector<Particle> grains = spray(300);
  Solver s(p, grains);
  s.advance(static_cast<Tick>(0.6 / p.dt));
  ASSERT_GT(s.removed().size(), 5u) << "the spray must lose some grains";
  ASSERT_LT(s.removed().size(), 290u);
  EXPECT_EQ(s.present() + s.removed().size(), s.size());
  double out = 0.0;
  Tick last = 0;
  for (const Removal& g : s.removed()) {
    out += g.mass;
    EXPECT_GT(g.position.y, p.walls.hi.y);
    EXPECT_EQ(g.face, 3u);
    EXPECT_GE(g.step, last);
    last = g.step;
  }
  double present = 0.0;
  for (double m : s.masses()) present += m;
  EXPECT_NEAR(out, present - s.present() * test::sphere_mass(test::kRadius), 1e-15);
  // Everyone present is in the box: below the open top, above the floor.
  std::vector<bool> gone(s.size(), false);
  for (const Removal& g : s.removed()) gone[g.id] = true;
  const std::vector<Vec3> x = s.positions();
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!gone[i]) {
      EXPECT_LE(x[i].y, p.walls.hi.y) << i;
      EXPECT_GT(x[i].y, 0.0) << i;
    }
  const Diagnostics d = s.diagnostics();
  EXPECT_TRUE(std::isfinite(d.kinetic_energy));
  EXPECT_LT(d.max_overlap_ratio, 0.05);
  // The deepest contact is a present grain's (the search once ran over the slots of the
  // start, past the present ones).
  if (d.max_overlap_ratio > 0.0) {
    EXPECT_FALSE(gone.at(d.max_overlap_particle)) << d.max_overlap_particle;
  }
}

// Solver::stream hands the by-id arrays out in blocks (what the DEM service writes into
// its State without a copy): over several blocks, with the slots sorted by cell and
// compacted past the particles removed, each id's entry is that particle's. Whole columns
// of grains 7 mm apart (6 mm grains: no contacts) are thrown up at the speed of their
// column, so every grain flies ballistically; the fast columns leave through the open top.
TEST(OpenDomain, TheArraysStreamedByIdAreEachParticlesOwn) {
  Params p = open_top();
  p.walls.hi = {0.2, 0.15, 0.2};
  p.dt = 1e-5;
  LatticeSpec lattice;
  lattice.lo = {0.0, 0.01, 0.0};
  lattice.hi = {0.2, 0.1, 0.2};
  lattice.spacing = 7e-3;
  lattice.fill = LatticeFill::kBottomUp;
  std::vector<Particle> grains;
  for (const Vec3& x : lattice_positions(lattice)) {
    const double up = 1.0 + std::fmod(37.0 * x.x + 53.0 * x.z, 0.02) * 100.0;  // 1 to 3 m/s by column
    grains.push_back(particle(x, {0.0, up, 0.0}));
  }
  ASSERT_GT(grains.size(), 2u * 4096u) << "the test needs several blocks";
  Solver s(p, grains);
  const Tick steps = 5000;
  s.advance(steps);
  ASSERT_GT(s.removed().size(), 1000u);
  ASSERT_GT(s.present(), 1000u);
  std::vector<const Removal*> left(grains.size(), nullptr);
  for (const Removal& g : s.removed()) left[g.id] = &g;

  const double t = static_cast<double>(steps) * p.dt;
  for (Solver::ById what : {Solver::ById::kPosition, Solver::ById::kVelocity, Solver::ById::kAngularVelocity}) {
    std::size_t id = 0, blocks = 0;
    s.stream(what, [&](std::span<const Vec3> block) {
      ++blocks;
      for (const Vec3& got : block) {
        const Particle& g0 = grains.at(id);
        if (const Removal* g = left[id]) {  // held as it left
          const Vec3 want = what == Solver::ById::kPosition   ? g->position
                            : what == Solver::ById::kVelocity ? g->velocity
                                                              : g->angular_velocity;
          EXPECT_TRUE(got == want) << "removed particle " << id;
        } else if (what == Solver::ById::kPosition) {  // exact for constant acceleration, to rounding
          // (half an ulp of 0.2 m a step, 1.4e-17, and the velocity's error times t)
          EXPECT_NEAR(got.y, g0.position.y + g0.velocity.y * t - 0.5 * kG * t * t, 1e-12) << id;
          EXPECT_EQ(got.x, g0.position.x) << id;
        } else if (what == Solver::ById::kVelocity) {
          // Two kicks a step, each rounded by at most half an ulp of 4 m/s (4.4e-16).
          EXPECT_NEAR(got.y, g0.velocity.y - kG * t, 2.0 * static_cast<double>(steps) * 4.4e-16) << id;
        } else {
          EXPECT_TRUE(got == Vec3{}) << id;
        }
        ++id;
      }
    });
    EXPECT_EQ(id, grains.size());
    EXPECT_GT(blocks, 2u);
  }
}

TEST(OpenDomain, RemovalIsIndependentOfThreadsAndResumesBitForBit) {
  for (bool sleeping : {false, true}) {
    Params p = open_top();
    p.dt = default_time_step(p, spray(1));
    p.sleep.enabled = sleeping;
    const std::vector<Particle> grains = spray(300);
    const Tick half = static_cast<Tick>(0.08 / p.dt), rest = static_cast<Tick>(0.22 / p.dt);
    auto run = [&](int threads) {
      Params q = p;
      q.threads = threads;
      Solver s(q, grains);
      s.advance(half + rest);
      return s;
    };
    const Solver one = run(1), two = run(2);
    ASSERT_GT(one.removed().size(), 5u);
    EXPECT_TRUE(same_bits(one.positions(), two.positions())) << "sleeping " << sleeping;
    EXPECT_TRUE(same_bits(one.velocities(), two.velocities())) << "sleeping " << sleeping;
    EXPECT_EQ(one.removed().size(), two.removed().size());

    // Saved part-way (some removed already, more to come), restored into a fresh solver.
    Solver first(p, grains);
    first.advance(half);
    const std::size_t removed_at_save = first.removed().size();
    ASSERT_GT(removed_at_save, 0u) << "the save must follow a removal";
    Solver resumed(p, grains);
    resumed.restore(first.save());
    resumed.advance(rest);
    EXPECT_GT(one.removed().size(), removed_at_save) << "particles must leave after the save too";
    EXPECT_TRUE(same_bits(one.positions(), resumed.positions())) << "sleeping " << sleeping;
    EXPECT_TRUE(same_bits(one.velocities(), resumed.velocities())) << "sleeping " << sleeping;
    ASSERT_EQ(one.removed().size(), resumed.removed().size());
    for (std::size_t k = 0; k < one.removed().size(); ++k) {
      EXPECT_EQ(one.removed()[k].id, resumed.removed()[k].id);
      EXPECT_EQ(one.removed()[k].step, resumed.removed()[k].step);
    }
  }
}

}  // namespace
}  // namespace cgc::dem
