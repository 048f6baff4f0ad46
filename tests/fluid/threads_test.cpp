// Determinism: the `mac` model gives bit-identical fields for 1 and 2 OpenMP threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>

#include "fluid/mac.hpp"
#include "fluid/parallel.hpp"
#include "fluid_test_util.hpp"

namespace cgc::fluid {
namespace {

Fields run(Preconditioner pc, int threads) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  // 24 x 40 x 24 = 23040 cells: above fluid_core's threading threshold
  // (fluid/parallel.hpp, 16384) and Eigen's for its sparse product (20000 non-zeros), so
  // every threaded loop runs threaded; a non-uniform bed whose porosity moves, solids in
  // motion, convection on.
  fluid::Setup s = test_util::paper_box(24, 0.6);
  s.grid.ny = 40;
  s.preconditioner = pc;
  EXPECT_TRUE(worth_threads(s.grid.cells()));
  Mac m(s);
  Exchange ex = test_util::bed_exchange(s.grid, 0.45, 1.2e3, 0.2);
  double t = 0.0;
  const double dt = 1e-3;
  for (int n = 0; n < 6; ++n, t += dt) {
    for (std::size_t c = 0; c < s.grid.cells(); ++c) {
      if (ex.beta[c] == 0.0) continue;
      const double q = static_cast<double>(c);
      ex.porosity[c] = 0.45 + 0.05 * std::sin(0.37 * q + 40.0 * t);
      ex.beta[c] = 1.2e3 * (1.0 + 0.3 * std::cos(0.11 * q));
      ex.solid_velocity[c] = Vec3{0.02 * std::sin(q), 0.05 * std::cos(0.5 * q), 0.0};
    }
    m.advance(t, dt, ex);
  }
  omp_set_num_threads(saved);
  return m.fields();
}

bool identical(const Fields& a, const Fields& b) {
  return a.velocity.size() == b.velocity.size() &&
         std::memcmp(a.velocity.data(), b.velocity.data(), a.velocity.size() * sizeof(Vec3)) == 0 &&
         std::memcmp(a.pressure.data(), b.pressure.data(), a.pressure.size() * sizeof(double)) ==
             0 &&
         std::memcmp(a.pressure_gradient.data(), b.pressure_gradient.data(),
                     a.pressure_gradient.size() * sizeof(Vec3)) == 0;
}

TEST(MacThreads, BitIdenticalForOneAndTwoThreadsWithMultigrid) {
  EXPECT_TRUE(identical(run(Preconditioner::multigrid, 1), run(Preconditioner::multigrid, 2)));
}

TEST(MacThreads, BitIdenticalForOneAndTwoThreadsWithJacobi) {
  EXPECT_TRUE(identical(run(Preconditioner::jacobi, 1), run(Preconditioner::jacobi, 2)));
}

}  // namespace
}  // namespace cgc::fluid
