// Sleeping particles (Params::sleep): a settled bed falls asleep and costs nothing while
// it sleeps; its forces and springs are held bit for bit; a force jump or a touch wakes
// the particles concerned and no others; the bookkeeping changes nothing while nothing
// sleeps; and sleeping stays independent of the thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/lattice.hpp"
#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::kG;
using test::particle;
using test::same_bits;

std::size_t count_asleep(const Solver& s) {
  std::size_t n = 0;
  for (bool b : s.asleep()) n += b ? 1 : 0;
  return n;
}

// A bed of 6 mm grains (PAPER.md Table 1) and its solver's parameters.
struct Bed {
  Params params;
  std::vector<Particle> particles;
};

// The grains on the points of `lattice`, in the box of its region, with sleeping on.
Bed on_lattice(const LatticeSpec& lattice) {
  Bed b;
  for (const Vec3& x : lattice_positions(lattice)) b.particles.push_back(particle(x));
  b.params.walls.lo = lattice.lo;
  b.params.walls.hi = lattice.hi;
  b.params.dt = default_time_step(b.params, b.particles);
  b.params.sleep.enabled = true;
  return b;
}

// `count` grains poured bottom-up into a box of `width` x `depth` (5 x 5 cm by default).
Bed pour(std::size_t count, double width = 0.05, double depth = 0.0) {
  LatticeSpec lattice;
  lattice.hi = {width, 0.3, depth > 0.0 ? depth : width};
  lattice.spacing = 6.3e-3;
  lattice.jitter = 1e-4;
  lattice.seed = 5;
  lattice.count = count;
  lattice.fill = LatticeFill::kBottomUp;
  return on_lattice(lattice);
}

// A bed at rest without a pour: `layers` layers of `side` x `side` touching grains, a
// simple cubic lattice in a box that it fills wall to wall, compressing under its own
// weight. A pour realises its random packing differently with every change of summation
// order (the cell numbering, the blocks of the threads), and some realisations leave a
// grain rolling free on the floor, or spinning about the normal of its only contacts, for
// seconds (2 of 8 jitter seeds of pour(400) past 1 s in one cell numbering:
// bench/dem/pour_settle, docs/PERFORMANCE.md, "The cells numbered up the bed"): the law
// has no rolling or twisting resistance, and such a grain is not asleep. The stack has no free grain in any order.
// (A poured bed falls asleep in AGrainDroppedOnASleepingBedWakesOnlyTheGrainsNearItsImpact,
// which does not need every grain asleep by a given time.)
Bed stack(std::size_t layers, int side = 10) {
  const double d = 2.0 * test::kRadius;
  LatticeSpec lattice;
  lattice.hi = {side * d, 0.3, side * d};
  lattice.spacing = d;
  lattice.count = static_cast<std::size_t>(side * side) * layers;
  lattice.fill = LatticeFill::kBottomUp;
  return on_lattice(lattice);
}

// Advances in chunks of `chunk` steps until every particle but `awake` sleeps; returns the
// steps taken (or `limit` if that never happens).
Tick until_asleep(Solver& s, Tick chunk, Tick limit, std::size_t awake = 0) {
  Tick done = 0;
  while (done < limit && count_asleep(s) + awake < s.size()) {
    s.advance(chunk);
    done += chunk;
  }
  return done;
}

// The diagnostics of a part-asleep solver (held pairs from a cache, the rest from the live
// particles) against a recount over every pair and wall: the same contacts exactly, and
// the same largest overlap, from the positions alone.
void expect_diagnostics_recount(const Solver& s) {
  const Diagnostics d = s.diagnostics(false);
  const std::vector<int> counts = s.contact_counts();
  double total = 0.0;
  for (int c : counts) total += c;
  EXPECT_EQ(d.mean_contacts, total / static_cast<double>(s.size()));
  const std::vector<Vec3> x = s.positions();
  const std::vector<double> r = s.radii();
  const Params& p = s.params();
  double worst = 0.0;
  std::size_t who = 0;  // the particle of the deepest contact (the lower id of a pair)
  auto take = [&](double ratio, std::size_t i) {
    if (ratio > worst) {
      worst = ratio;
      who = i;
    }
  };
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double gap = r[i] + r[j] - norm(x[i] - x[j]);
      if (gap > 0.0) take(gap / (r[i] + r[j]), i);
    }
    for (int a = 0; a < 3; ++a) {
      if (p.walls.enabled[2 * a]) take((r[i] - (x[i][a] - p.walls.lo[a])) / (2.0 * r[i]), i);
      if (p.walls.enabled[2 * a + 1]) take((r[i] - (p.walls.hi[a] - x[i][a])) / (2.0 * r[i]), i);
    }
  }
  EXPECT_NEAR(d.max_overlap_ratio, worst, 1e-12);
  EXPECT_GT(d.max_overlap_ratio, 0.0);
  EXPECT_EQ(d.max_overlap_particle, who);
}

TEST(Sleep, SettledBedFallsAsleepAndHoldsItsForcesBitForBit) {
  const Bed b = stack(4);
  ASSERT_EQ(b.particles.size(), 400u);
  Solver s(b.params, b.particles);
  // The stack compresses and falls asleep in 26.6 ms (measured, in either cell numbering);
  // 0.1 s is the limit.
  const Tick limit = static_cast<Tick>(0.1 / b.params.dt);
  const Tick taken = until_asleep(s, 100, limit);
  ASSERT_LT(taken, limit) << count_asleep(s) << " of " << s.size() << " asleep";
  std::printf("[ sleep ] the stack of %zu grains all asleep at t = %.1f ms\n", s.size(),
              1e3 * static_cast<double>(taken) * b.params.dt);
  const SleepStats st = s.sleep_stats();
  EXPECT_EQ(st.asleep, s.size());
  EXPECT_GE(st.sleeps, s.size());

  // Asleep, the bed is held: positions, forces and springs do not change by one bit over
  // 2,000 more steps, and those steps are counted as slept.
  const std::vector<Vec3> x0 = s.positions(), f0 = s.contact_forces();
  const std::vector<Solver::Spring> xi0 = s.springs();
  const std::uint64_t rev0 = s.revision();
  ASSERT_GT(xi0.size(), s.size());  // a packed bed: more touching pairs than grains
  s.advance(2000);
  EXPECT_TRUE(same_bits(x0, s.positions()));
  EXPECT_TRUE(same_bits(f0, s.contact_forces()));
  const std::vector<Solver::Spring> xi1 = s.springs();
  ASSERT_EQ(xi0.size(), xi1.size());
  EXPECT_EQ(std::memcmp(xi0.data(), xi1.data(), xi0.size() * sizeof(Solver::Spring)), 0);
  EXPECT_EQ(s.revision(), rev0);
  EXPECT_EQ(s.sleep_stats().steps_all_asleep - st.steps_all_asleep, 2000u);
  EXPECT_EQ(s.sleep_stats().particle_steps_slept - st.particle_steps_slept, 2000u * s.size());
  for (const Vec3& v : s.velocities()) ASSERT_EQ(norm(v), 0.0);
  expect_diagnostics_recount(s);

  // The bed at rest is in equilibrium: the contact forces carry its weight. Sum of the
  // vertical contact forces = total weight within the sleep criterion (2 % of each weight).
  double fy = 0.0, weight = 0.0;
  const std::vector<double> m = s.masses();
  for (std::size_t i = 0; i < m.size(); ++i) {
    fy += f0[i].y;
    weight += m[i] * kG;
  }
  EXPECT_NEAR(fy, weight, 0.02 * weight);
}

TEST(Sleep, AnUpwardForceAboveTheWeightWakesTheBedAtOnce) {
  const Bed b = stack(4);
  Solver s(b.params, b.particles);
  ASSERT_LT(until_asleep(s, 100, static_cast<Tick>(0.1 / b.params.dt)),
            static_cast<Tick>(0.1 / b.params.dt));
  // 1.5 weights up (a gas above lift-off) wakes every particle in the next step.
  const std::vector<double> m = s.masses();
  std::vector<Vec3> f(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) f[i] = {0.0, 1.5 * m[i] * kG, 0.0};
  s.set_external_forces(f);
  const std::vector<Vec3> x0 = s.positions();
  s.advance(1);
  EXPECT_EQ(count_asleep(s), 0u);
  // Net upward force 0.5 m g on the top grains, and the springs of the compressed stack
  // let go below them: after 200 more steps every grain rose.
  s.advance(200);
  const std::vector<Vec3> x1 = s.positions();
  std::size_t rose = 0;
  for (std::size_t i = 0; i < x0.size(); ++i) rose += x1[i].y > x0[i].y ? 1 : 0;
  EXPECT_EQ(rose, x0.size());
}

TEST(Sleep, ADroppedGrainWakesTheGrainItHitsAndNoOthers) {
  // A floor of 25 grains 2.5 diameters apart: each its own island (walls do not link).
  // Once they sleep, a grain dropped from 2 cm onto the middle one wakes that island only.
  Params p;
  p.walls.lo = {0, 0, 0};
  p.walls.hi = {0.08, 0.1, 0.08};
  p.sleep.enabled = true;
  std::vector<Particle> ps;
  const double d = 6e-3, gap = 2.5 * d;
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 5; ++k) ps.push_back(particle({0.01 + gap * i, 3e-3, 0.01 + gap * k}));
  const std::size_t middle = 12;
  // The dropped grain waits far above the floor, in a corner, until the floor sleeps: it
  // is moved in by a second solver built from the sleeping state (below).
  p.dt = default_time_step(p, ps);
  Solver floor(p, ps);
  ASSERT_LT(until_asleep(floor, 100, static_cast<Tick>(0.5 / p.dt)), static_cast<Tick>(0.5 / p.dt));
  EXPECT_EQ(floor.sleep_stats().sleeps, 25u);

  // The drop: start the floor asleep (sleeping again within the window) with the new grain.
  std::vector<Particle> with_drop;
  const std::vector<Vec3> x = floor.positions();
  for (const Vec3& q : x) with_drop.push_back(particle(q));
  with_drop.push_back(particle(x[middle] + Vec3{0.0, 0.02, 0.0}));
  Solver s(p, with_drop);
  // The floor falls asleep again (all quiet from the start) while the grain falls: 2 cm take
  // sqrt(2 h / g) = 64 ms; the sleep window is 5 ms.
  const Tick window = static_cast<Tick>(0.01 / p.dt);
  s.advance(window);
  std::vector<bool> asleep = s.asleep();
  for (std::size_t i = 0; i < x.size(); ++i) ASSERT_TRUE(asleep[i]) << i;
  ASSERT_FALSE(asleep[x.size()]);
  const std::vector<Vec3> resting = s.positions();
  // Fall and hit: 64 ms, then 10 ms of contact.
  s.advance(static_cast<Tick>(0.075 / p.dt));
  EXPECT_EQ(s.sleep_stats().wakes, 1u);
  asleep = s.asleep();
  // The middle grain was hit: woken and pushed into the floor. The others did not move by
  // one bit.
  const std::vector<Vec3> after = s.positions();
  EXPECT_NE(after[middle].y, resting[middle].y);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i == middle) continue;
    EXPECT_TRUE(asleep[i]) << "grain " << i << " far from the impact woke";
    EXPECT_EQ(std::memcmp(&after[i], &resting[i], sizeof(Vec3)), 0) << "grain " << i << " moved";
  }
}

TEST(Sleep, NothingAsleepChangesNothing) {
  // With thresholds no particle can meet, the bookkeeping runs and never fires: results
  // are bit-identical to the solver without sleeping.
  Bed b = pour(400);
  Params off = b.params;
  off.sleep.enabled = false;
  b.params.sleep.speed = 0.0;
  Solver on(b.params, b.particles), plain(off, b.particles);
  on.advance(3000);
  plain.advance(3000);
  EXPECT_EQ(count_asleep(on), 0u);
  EXPECT_TRUE(same_bits(on.positions(), plain.positions()));
  EXPECT_TRUE(same_bits(on.velocities(), plain.velocities()));
  EXPECT_TRUE(same_bits(on.angular_velocities(), plain.angular_velocities()));
}

TEST(Sleep, TheFirstSleepersWaitUntilTheyAreABatch) {
  // Four grains resting on the floor, far apart, and 30 grains falling from 35 to 45 cm
  // (0.27 s to reach it): 4 of 34 are quiescent, under the batch of 0.2, so none sleeps
  // while the rest fall and the run is bit-identical to one without sleeping. With a batch
  // of 0 the four sleep once the window (5 ms) has passed.
  Params p;
  p.walls.lo = {0, 0, 0};
  p.walls.hi = {0.1, 0.5, 0.1};
  p.sleep.enabled = true;
  std::vector<Particle> ps;
  for (int k = 0; k < 4; ++k) ps.push_back(particle({0.02 + 0.02 * k, 3e-3, 0.05}));
  for (int i = 0; i < 30; ++i)
    ps.push_back(particle({0.015 + 0.014 * (i % 6), 0.35 + 0.02 * (i / 6), 0.03 + 0.008 * (i % 5)}));
  p.dt = default_time_step(p, ps);
  ASSERT_DOUBLE_EQ(p.sleep.batch, 0.2);
  Params off = p, eager = p;
  off.sleep.enabled = false;
  eager.sleep.batch = 0.0;
  Solver s(p, ps), plain(off, ps), first(eager, ps);
  const Tick steps = static_cast<Tick>(0.05 / p.dt);  // 10 windows, before any lands
  s.advance(steps);
  plain.advance(steps);
  first.advance(steps);
  EXPECT_EQ(s.sleep_stats().sleeps, 0u);
  EXPECT_TRUE(same_bits(s.positions(), plain.positions()));
  EXPECT_TRUE(same_bits(s.velocities(), plain.velocities()));
  EXPECT_EQ(first.sleep_stats().sleeps, 4u);
  const std::vector<bool> asleep = first.asleep();
  for (std::size_t i = 0; i < ps.size(); ++i) EXPECT_EQ(asleep[i], i < 4) << i;
}

TEST(Sleep, OneAndTwoThreadsGiveBitIdenticalResults) {
  // 2,304 grains (above the solver's threshold for threads) stacked four high on a
  // lattice of touching spheres, falling asleep as they compress under gravity (the
  // slowest mode of a four-high stack decays in a few ms; a tall one takes far longer).
  // Then half the columns are lifted by 2 weights for 10 ms and dropped: they wake, fly,
  // fall back onto each other and the sleeping half, and fall asleep again, at the same
  // steps on any thread count.
  Bed b = stack(4, 24);
  const Tick ms = static_cast<Tick>(std::round(1e-3 / b.params.dt));
  const int saved = omp_get_max_threads();
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Solver s(b.params, b.particles);
    s.advance(40 * ms);
    const std::size_t n = s.size();
    std::vector<Vec3> lift(n), none(n);
    const std::vector<Vec3> x = s.positions();
    const std::vector<double> m = s.masses();
    for (std::size_t i = 0; i < n; ++i)
      if (x[i].x < 0.5 * b.params.walls.hi.x) lift[i] = {0.0, 2.0 * m[i] * kG, 0.0};
    s.set_external_forces(lift);
    s.advance(10 * ms);
    s.set_external_forces(none);
    s.advance(60 * ms);
    return s;
  };
  Solver one = run(1);
  Solver two = run(2);
  omp_set_num_threads(saved);
  const SleepStats a = one.sleep_stats(), c = two.sleep_stats();
  std::printf(
      "[ sleep ] %zu of %zu asleep at the end; %llu particle-steps slept, %llu sleeps, "
      "%llu wakes\n",
      a.asleep, one.size(), static_cast<unsigned long long>(a.particle_steps_slept),
      static_cast<unsigned long long>(a.sleeps), static_cast<unsigned long long>(a.wakes));
  // Particles slept and woke, and the run ends with some asleep and some awake.
  EXPECT_GT(a.sleeps, a.wakes);
  EXPECT_GT(a.wakes, 0u);
  EXPECT_GT(a.asleep, 0u);
  EXPECT_LT(a.asleep, one.size());
  EXPECT_EQ(a.particle_steps_slept, c.particle_steps_slept);
  EXPECT_EQ(a.sleeps, c.sleeps);
  EXPECT_EQ(a.wakes, c.wakes);
  EXPECT_EQ(a.asleep, c.asleep);
  EXPECT_TRUE(same_bits(one.positions(), two.positions()));
  EXPECT_TRUE(same_bits(one.velocities(), two.velocities()));
  EXPECT_TRUE(same_bits(one.contact_forces(), two.contact_forces()));
  const Diagnostics d1 = one.diagnostics(), d2 = two.diagnostics();
  EXPECT_EQ(std::memcmp(&d1, &d2, sizeof(Diagnostics)), 0);
  expect_diagnostics_recount(one);
}

TEST(Sleep, AGrainDroppedOnASleepingBedWakesOnlyTheGrainsNearItsImpact) {
  // A packed bed of 340 grains of 6 mm (two layers and part of a third) in an 18 x 3.6 cm
  // box, and a 3 mm grain held above its middle by an external force equal to its weight:
  // they fall asleep, the bed with its contact forces and springs, every grain of it: a grain
  // still rolling off its perch at the release would wake half the bed in either run, and
  // its path differs between them in the last bits (a neighbour-list build that the falling
  // grain triggers lists its pairs in another order).
  // Then the small grain is let down at v0 = 1 cm/s (a linearised drag towards a gas
  // moving down at v0, relaxation time 5 ms). It lands with a peak force of about
  // v0 sqrt(k_n m) = 3 weights of a bed grain and then rests on the bed with its own
  // weight (1/8 of a bed grain's) and the drag's push (0.1 of its own).
  // The same run without the landing (the small grain held where it was) is the control:
  // the landing is what the two runs differ by, whatever the rattlers do meanwhile.
  Bed b = pour(340, 0.18, 0.036);
  const double v0 = 1e-2, rd = 1.5e-3;  // [m/s], [m]
  const std::size_t n = b.particles.size(), drop = n;
  b.particles.push_back(particle({0.09, 0.025, 0.018}, {}, rd));
  b.params.dt = default_time_step(b.params, b.particles);  // t_c / 20 of the small grain
  const Tick ms = static_cast<Tick>(std::round(1e-3 / b.params.dt));
  struct Outcome {
    std::vector<Vec3> x0, x1;  // before the landing, and 0.3 s after it
    std::vector<bool> asleep0;
    std::size_t hit = 0;       // the bed grain it landed on
    Vec3 landing;
    Tick steps = 0;            // from the release to the end
    bool settled = false;      // all asleep before the release
  };
  auto run = [&](Tick steps) {  // steps < 0: land; else the control, for `steps`
    Solver s(b.params, b.particles);
    const std::vector<double> m = s.masses();
    std::vector<Vec3> hold(n + 1);
    hold[drop] = {0.0, m[drop] * kG, 0.0};
    s.set_external_forces(hold);
    const Tick limit = static_cast<Tick>(3.0 / b.params.dt);
    Outcome o;
    o.settled = until_asleep(s, 100, limit) < limit;
    o.x0 = s.positions();
    o.asleep0 = s.asleep();
    if (steps >= 0) {
      s.advance(steps);
      o.x1 = s.positions();
      return o;
    }
    std::vector<double> beta(n + 1, 0.0);
    std::vector<Vec3> gas(n + 1);
    beta[drop] = m[drop] / 5e-3;
    gas[drop] = {0.0, -v0, 0.0};
    s.set_linearised_drag(beta, gas);
    o.hit = n;
    for (int k = 0; k < 2000 && o.hit == n; ++k) {
      s.advance(ms);
      o.steps += ms;
      const std::vector<Vec3> x = s.positions();
      for (std::size_t i = 0; i < n; ++i)
        if (norm(x[i] - x[drop]) < test::kRadius + rd) o.hit = i;
    }
    o.landing = s.positions()[drop];
    s.advance(300 * ms);
    o.steps += 300 * ms;
    o.x1 = s.positions();
    return o;
  };
  const Outcome land = run(-1);
  ASSERT_LT(land.hit, n) << "the grain never reached the bed";
  const Outcome control = run(land.steps);
  ASSERT_TRUE(land.settled);
  ASSERT_TRUE(land.asleep0[drop]);
  ASSERT_EQ(std::memcmp(land.x0.data(), control.x0.data(), n * sizeof(Vec3)), 0);
  // The grain it landed on was woken and pushed.
  EXPECT_NE(std::memcmp(&land.x1[land.hit], &control.x1[land.hit], sizeof(Vec3)), 0);
  // Every grain more than 5 cm (8 diameters) from the landing ends bit for bit where it
  // does without the landing.
  std::size_t far = 0, affected = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool differs = std::memcmp(&land.x1[i], &control.x1[i], sizeof(Vec3)) != 0;
    affected += differs ? 1 : 0;
    if (norm(land.x0[i] - land.landing) < 0.05) continue;
    ++far;
    EXPECT_FALSE(differs) << "grain " << i << ", " << norm(land.x0[i] - land.landing)
                          << " m from the landing, moved";
  }
  EXPECT_GT(far, 100u);
  std::printf("[ sleep ] a 3 mm grain landed at 1 cm/s: %zu of %zu bed grains moved by it, none of the "
              "%zu far ones\n",
              affected, n, far);
}

}  // namespace
}  // namespace cgc::dem
