// pour_settle: how long a poured bed takes to fall asleep, over jitter seeds. The grains of
// tests/dem/test_sleep.cpp's pour() (6 mm, PAPER.md Table 1) start on a simple cubic lattice
// of the given spacing, 0.1 mm of jitter, filled bottom-up into a WIDTH x WIDTH box, and
// fall with Params::sleep on, on one thread. For each seed it prints the simulated time at
// which every grain is asleep (or that they are not by 2 s), and the grains still awake
// then: their height, speed, spin and pair contacts (a grain rolling free on the floor has
// none; one spinning under a grain straight above it has one).
//
//   pour_settle [--width W] [--spacing S] [--count N] [--seeds K]
//
// Defaults: the tests' pour(400), W = 0.05 m, S = 6.3 mm, N = 400, seeds 1-8.
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/lattice.hpp"
#include "dem/solver.hpp"

int main(int argc, char** argv) {
  using namespace cgc;
  double width = 0.05, spacing = 6.3e-3;
  std::size_t count = 400;
  int seeds = 8;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--width") width = std::atof(argv[i + 1]);
    else if (a == "--spacing") spacing = std::atof(argv[i + 1]);
    else if (a == "--count") count = static_cast<std::size_t>(std::atol(argv[i + 1]));
    else if (a == "--seeds") seeds = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "pour_settle: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  omp_set_num_threads(1);
  constexpr double kRadius = 3e-3, kLimit = 2.0;  // [m], [s]
  for (int seed = 1; seed <= seeds; ++seed) {
    LatticeSpec lattice;
    lattice.hi = {width, 0.3, width};
    lattice.spacing = spacing;
    lattice.jitter = 1e-4;
    lattice.seed = static_cast<std::uint64_t>(seed);
    lattice.count = count;
    lattice.fill = LatticeFill::kBottomUp;
    std::vector<dem::Particle> ps;
    for (const Vec3& x : lattice_positions(lattice)) {
      dem::Particle q;
      q.position = x;
      q.radius = kRadius;
      q.density = 1000.0;
      ps.push_back(q);
    }
    dem::Params p;
    p.walls.lo = lattice.lo;
    p.walls.hi = lattice.hi;
    p.dt = dem::default_time_step(p, ps);
    p.sleep.enabled = true;
    dem::Solver s(p, ps);
    auto asleep = [&] {
      std::size_t n = 0;
      for (bool b : s.asleep()) n += b ? 1 : 0;
      return n;
    };
    Tick done = 0;
    const Tick limit = static_cast<Tick>(kLimit / p.dt);
    while (done < limit && asleep() < s.size()) {
      s.advance(100);
      done += 100;
    }
    if (asleep() == s.size()) {
      std::printf("seed %d: all %zu asleep at t = %.3f s\n", seed, s.size(), static_cast<double>(done) * p.dt);
      continue;
    }
    std::printf("seed %d: %zu of %zu asleep at t = %.1f s\n", seed, asleep(), s.size(), kLimit);
    const std::vector<bool> a = s.asleep();
    const std::vector<Vec3> x = s.positions(), v = s.velocities(), w = s.angular_velocities();
    const std::vector<int> contacts = s.contact_counts();
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!a[i])
        std::printf("  awake: grain %zu at height %.4f m, |v| %.2e m/s, spin (%.2e %.2e %.2e) rad/s, %d pair contacts\n",
                    i, x[i].y, norm(v[i]), w[i].x, w[i].y, w[i].z, contacts[i]);
  }
  return 0;
}
