// Bit-identical results whatever the thread count, and the by-id API hiding the
// internal reordering by cell.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "core/error.hpp"
#include "core/lattice.hpp"
#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::particle;
using test::same_bits;

// A dense box of 4 mm grains on a jittered lattice with random velocities (0.3 m/s rms
// per axis), colliding and settling under gravity.
struct Box {
  Params params;
  std::vector<Particle> particles;
};

Box settling_box() {
  Box b;
  const double r = 2e-3;
  LatticeSpec lattice;
  lattice.hi = {0.06, 0.12, 0.06};
  lattice.spacing = 2.1 * r;
  lattice.jitter = 0.04 * r;
  lattice.seed = 3;
  lattice.count = 5000;  // above the solver's threshold for running threaded
  lattice.fill = LatticeFill::kBottomUp;
  test::Lcg rng{17};
  for (const Vec3& x : lattice_positions(lattice))
    b.particles.push_back(particle(x, {rng.next(), rng.next(), rng.next()}, r));
  b.params.walls.lo = {0, 0, 0};
  b.params.walls.hi = lattice.hi;
  b.params.dt = default_time_step(b.params, b.particles);
  return b;
}

// A solver on `b` advanced `steps` steps on `threads` OpenMP threads.
Solver run_on(const Box& b, int threads, Tick steps) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  Solver s(b.params, b.particles);
  s.advance(steps);
  omp_set_num_threads(saved);
  return s;
}

TEST(Determinism, OneAndTwoThreadsGiveBitIdenticalResults) {
  // 3000 steps (0.02 s) of a dense colliding gas on a floor, with tens of neighbour-list
  // rebuilds and re-sorts. Any order-dependent sum would differ in the last bits after
  // the first contact and diverge from there.
  const Box b = settling_box();
  Solver one = run_on(b, 1, 3000);
  Solver two = run_on(b, 2, 3000);
  EXPECT_GT(one.neighbour_builds(), 10u);
  // Contacts exercised: ~0.09 per grain at any instant (measured), each lasting ~20
  // steps, so every grain collides several times over the run.
  EXPECT_GT(one.diagnostics().mean_contacts, 0.05);
  EXPECT_TRUE(same_bits(one.positions(), two.positions()));
  EXPECT_TRUE(same_bits(one.velocities(), two.velocities()));
  EXPECT_TRUE(same_bits(one.angular_velocities(), two.angular_velocities()));
  const Diagnostics d1 = one.diagnostics(), d2 = two.diagnostics();
  EXPECT_EQ(std::memcmp(&d1, &d2, sizeof(Diagnostics)), 0);
}

TEST(Determinism, ThreadBlocksThinnerThanACellLayerGiveTheSameBits) {
  // The force pass gives each thread a block of consecutive particles (sorted by cell)
  // and evaluates the pairs that reach into a later block first. With 16 threads a block
  // holds about 310 of the 5,000 grains, fewer than one layer of cells along z (the
  // slowest index of the sort: 13 such layers of 4.4 mm cells, about 385 grains each), so
  // a pair between two layers can reach past the next block.
  // The sums must still come out in the one order the single thread uses.
  const Box b = settling_box();
  Solver one = run_on(b, 1, 600);
  Solver many = run_on(b, 16, 600);
  EXPECT_GT(one.diagnostics().mean_contacts, 0.05);
  EXPECT_TRUE(same_bits(one.positions(), many.positions()));
  EXPECT_TRUE(same_bits(one.velocities(), many.velocities()));
  EXPECT_TRUE(same_bits(one.angular_velocities(), many.angular_velocities()));
  EXPECT_TRUE(same_bits(one.contact_forces(), many.contact_forces()));
}

TEST(Determinism, ReorderingStaysHiddenBehindParticleIds) {
  // Distinct radii tag the particles; after many re-sorts by cell, every by-id array
  // still belongs to the same particle: radii come back as given, and no particle jumps
  // between steps by more than its speed allows.
  Box b = settling_box();
  b.particles.resize(3000);
  for (std::size_t i = 0; i < b.particles.size(); ++i)
    b.particles[i].radius = 1.6e-3 + 0.4e-3 * static_cast<double>(i) / 3000.0;
  b.params.dt = default_time_step(b.params, b.particles);
  Solver s(b.params, b.particles);
  std::vector<Vec3> before = s.positions();
  // Over 10 steps a grain moves 10 dt |v| = 0.07 mm at 1 m/s; a mix-up of ids would
  // show as a jump of at least a grain spacing (>= 3.2 mm). Bound: 10 dt x 20 m/s.
  for (int chunk = 0; chunk < 300; ++chunk) {
    s.advance(10);
    const std::vector<Vec3> after = s.positions();
    for (std::size_t i = 0; i < after.size(); ++i)
      ASSERT_LT(norm(after[i] - before[i]), 20.0 * 10 * b.params.dt) << "particle " << i;
    before = after;
  }
  EXPECT_GT(s.neighbour_builds(), 5u);
  const std::vector<double> r = s.radii();
  for (std::size_t i = 0; i < r.size(); ++i) ASSERT_EQ(r[i], b.particles[i].radius);
}


// Checkpoints (Solver::save / restore): a solver built from the same Params and particles
// and given the image of another one half way continues bit-identically, on another
// thread count: the particles in memory order, the springs, the neighbour list and the
// forces of the last step all travel in the image. Checked on the settling box (contacts,
// rebuilds, rotation), with the linearised drag and external forces on, and with sleeping.
void expect_resume_is_bit_identical(const Box& b, bool with_forces) {
  const int saved = omp_get_max_threads();
  const std::size_t n = b.particles.size();
  std::vector<Vec3> force(n, Vec3{0.0, 1e-5, 0.0}), u(n, Vec3{0.0, 0.3, 0.0});
  std::vector<double> beta(n, 2e-4);
  auto forces = [&](Solver& s) {
    if (!with_forces) return;
    s.set_external_forces(force);
    s.set_linearised_drag(beta, u);
  };
  omp_set_num_threads(1);
  Solver whole(b.params, b.particles);
  forces(whole);
  whole.advance(1000);  // two calls, as the resumed run makes (revision() counts calls)
  whole.advance(1000);
  Solver first(b.params, b.particles);
  forces(first);
  first.advance(1000);
  const std::string image = first.save();
  omp_set_num_threads(2);
  Solver resumed(b.params, b.particles);
  resumed.restore(image);
  EXPECT_EQ(resumed.steps_done(), 1000);
  resumed.advance(1000);
  omp_set_num_threads(saved);
  EXPECT_GT(whole.neighbour_builds(), 3u);
  EXPECT_TRUE(same_bits(whole.positions(), resumed.positions()));
  EXPECT_TRUE(same_bits(whole.velocities(), resumed.velocities()));
  EXPECT_TRUE(same_bits(whole.angular_velocities(), resumed.angular_velocities()));
  EXPECT_TRUE(same_bits(whole.contact_forces(), resumed.contact_forces()));
  EXPECT_EQ(whole.revision(), resumed.revision());
  EXPECT_EQ(whole.steps_done(), resumed.steps_done());
  const Diagnostics d1 = whole.diagnostics(), d2 = resumed.diagnostics();
  EXPECT_EQ(std::memcmp(&d1, &d2, sizeof(Diagnostics)), 0);
}

TEST(Checkpoint, ARestoredSolverContinuesBitIdentically) {
  expect_resume_is_bit_identical(settling_box(), false);
}

TEST(Checkpoint, ARestoredSolverWithDragContinuesBitIdentically) {
  expect_resume_is_bit_identical(settling_box(), true);
}

TEST(Checkpoint, ARestoredSleepingSolverContinuesBitIdentically) {
  Box b = settling_box();
  b.params.sleep.enabled = true;
  b.params.sleep.speed = 0.05;  // loose, so that grains fall asleep within the 2000 steps
  b.params.sleep.force = 0.5;
  b.params.sleep.time = 2e-3;
  expect_resume_is_bit_identical(b, false);
}

TEST(Checkpoint, AnImageOfAnotherRunIsRefused) {
  Box b = settling_box();
  Solver s(b.params, b.particles);
  const std::string image = s.save();
  Box fewer = b;
  fewer.particles.resize(100);
  Solver other(fewer.params, fewer.particles);
  EXPECT_THROW(other.restore(image), RunError);                         // another particle count
  EXPECT_THROW(s.restore(image.substr(0, image.size() / 2)), RunError);  // truncated
  EXPECT_THROW(s.restore(image + "x"), RunError);                       // bytes left over
  std::string damaged = image;
  damaged[3] ^= 0x20;  // inside the layout tag
  EXPECT_THROW(s.restore(damaged), RunError);
}

}  // namespace
}  // namespace cgc::dem
