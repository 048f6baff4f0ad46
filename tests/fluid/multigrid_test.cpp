// The multigrid preconditioner: a symmetric positive definite operator whose conjugate-
// gradient iteration count stays flat as the grid is refined, and the same pressure as the
// diagonal preconditioner.
#include <gtest/gtest.h>

#include <cmath>

#include "fluid/mac.hpp"
#include "fluid/multigrid.hpp"
#include "fluid_test_util.hpp"

namespace cgc::fluid {
namespace {

// First step from rest on the paper's bed (the hardest solve: no warm start) at 8 x 24 x 8,
// 16 x 48 x 16 and 32 x 96 x 32 cells. Geometric multigrid keeps the count nearly
// independent of h; the bound 2.5x the coarsest count allows for the mild growth of
// aggregation with piecewise-constant transfer, while diagonal scaling grows ~2x per
// refinement (the condition number grows as h^-2).
TEST(Multigrid, IterationsStayFlatUnderRefinement) {
  int first = 0;
  for (int n : {8, 16, 32}) {
    fluid::Setup s = test_util::paper_box(n, 0.5);
    Mac m(s);
    const Exchange ex = test_util::bed_exchange(s.grid, 0.4, 1.4e3, 0.2);
    const int it = m.advance(0.0, 1e-3, ex).iterations;
    if (n == 8) first = it;
    EXPECT_LE(it, 2.5 * first + 2) << n << " cells across";
  }
}

// The two preconditioners solve the same system: with tolerance 1e-12 their pressures
// agree to ~1e-12 of the largest pressure; 1e-9 allows for the conditioning (~1e3 in the
// error-to-residual ratio on this grid).
TEST(Multigrid, SamePressureAsDiagonalScaling) {
  fluid::Setup s = test_util::paper_box(8, 0.5);
  s.pressure_tolerance = 1e-12;
  s.max_iterations = 5000;
  const Exchange ex = test_util::bed_exchange(s.grid, 0.4, 1.4e3, 0.2);
  fluid::Setup sj = s;
  sj.preconditioner = Preconditioner::jacobi;
  Mac a(s), b(sj);
  a.advance(0.0, 1e-3, ex);
  b.advance(0.0, 1e-3, ex);
  double pmax = 0.0;
  for (double p : a.fields().pressure) pmax = std::max(pmax, std::abs(p));
  for (std::size_t c = 0; c < s.grid.cells(); ++c)
    ASSERT_NEAR(a.fields().pressure[c], b.fields().pressure[c], 1e-9 * pmax);
}

// One V-cycle is symmetric, x.(M^-1 y) = y.(M^-1 x), and positive, x.(M^-1 x) > 0, as
// conjugate gradients need; checked on the pressure matrix of a bed step.
TEST(Multigrid, VCycleIsSymmetricPositiveDefinite) {
  fluid::Setup s = test_util::paper_box(12, 0.5);
  Mac m(s);
  const Exchange ex = test_util::bed_exchange(s.grid, 0.4, 1.4e3, 0.2);
  m.advance(0.0, 1e-3, ex);
  Projection proj(m.mac_grid(), Preconditioner::multigrid, 1e-8, 100);
  // Rebuild the matrix of a step through a projection of its own.
  FaceArrays uhat = make_face_arrays(m.mac_grid()), a = make_face_arrays(m.mac_grid(), 1.0), u;
  FaceExchange fx{make_face_arrays(m.mac_grid()), make_face_arrays(m.mac_grid()),
                  make_face_arrays(m.mac_grid())};
  exchange_to_faces(m.mac_grid(), ex, fx);
  MomentumOptions opt;
  predict(m.mac_grid(), opt, 1e-3, m.face_velocity(), fx, uhat, a);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(s.grid.cells()));
  proj.project(uhat, a, fx.porosity, ex.porosity, ex.porosity, 1e-3, p, u);
  Multigrid mgp;
  mgp.set_grid(m.mac_grid().n);
  mgp.compute(proj.matrix());
  EXPECT_GE(mgp.levels(), 2);
  const Eigen::Index n = proj.matrix().rows();
  Eigen::VectorXd x(n), y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    x[i] = std::sin(0.3 * static_cast<double>(i));
    y[i] = std::cos(0.17 * static_cast<double>(i) + 1.0);
  }
  const double xy = x.dot(mgp.solve(y)), yx = y.dot(mgp.solve(x));
  EXPECT_NEAR(xy, yx, 1e-10 * std::abs(xy));  // round-off of ~1e5 terms
  EXPECT_GT(x.dot(mgp.solve(x)), 0.0);
  EXPECT_GT(y.dot(mgp.solve(y)), 0.0);
}

}  // namespace
}  // namespace cgc::fluid
