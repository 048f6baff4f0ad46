#pragma once
// Helpers shared by the coupling tests: the paper's grid and random particle beds.
#include <cmath>
#include <random>
#include <vector>

#include "core/grid.hpp"
#include "core/vec3.hpp"
#include "coupling/particles.hpp"

namespace cgc::coupling::testing {

/// The paper's box: 0.1 x 0.3 x 0.1 m on 10 x 30 x 10 cells of 1 cm.
inline Grid paper_grid() { return Grid{10, 30, 10, Vec3{0, 0, 0}, Vec3{0.1, 0.3, 0.1}}; }

/// Owning particle arrays with a ParticleSet view.
struct Bed {
  std::vector<Vec3> x, v;
  std::vector<double> r, df;
  ParticleSet view() const { return ParticleSet{x, v, r, df}; }
  double volume() const {
    double s = 0;
    for (double q : r) s += 4.0 / 3.0 * 3.14159265358979323846 * q * q * q;
    return s;
  }
};

/// n random particles of diameters in [d_min, d_max] with centres anywhere in the box
/// (so some straddle faces, corners and poke through walls), random velocities up to
/// 0.5 m/s; coarse grains with d_f = d / s when s > 1.
inline Bed random_bed(const Grid& g, int n, double d_min, double d_max, unsigned seed, double s = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Bed b;
  for (int i = 0; i < n; ++i) {
    b.x.push_back({g.lo.x + u(rng) * (g.hi.x - g.lo.x), g.lo.y + u(rng) * (g.hi.y - g.lo.y),
                   g.lo.z + u(rng) * (g.hi.z - g.lo.z)});
    b.v.push_back({u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5});
    const double d = d_min + (d_max - d_min) * u(rng);
    b.r.push_back(0.5 * d);
    if (s > 1.0) b.df.push_back(d / s);
  }
  return b;
}

}  // namespace cgc::coupling::testing
