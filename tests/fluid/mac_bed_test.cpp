// The `mac` model on fixed porous beds: the steady pressure gradient against the closed
// form of the Di Felice drag, the exchange treatment, and the solver's failure path.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "core/error.hpp"
#include "fluid/mac.hpp"
#include "fluid_test_util.hpp"

namespace cgc::fluid {
namespace {

using test_util::bed_exchange;
using test_util::layer_mean;
using test_util::paper_box;

// Mean dP/dy over layers [j0, j1) of the bed, from the layer-mean pressures [Pa/m].
double bed_gradient(const Model& m, const Grid& g, int j0, int j1) {
  const auto& p = m.fields().pressure;
  const double p0 = layer_mean(g, j0, [&](std::size_t c) { return p[c]; });
  const double p1 = layer_mean(g, j1, [&](std::size_t c) { return p[c]; });
  return (p1 - p0) / ((j1 - j0) * g.spacing().y);
}

// A fixed uniform bed of 2 mm spheres at eps = 0.4 in the lower two thirds of the paper's
// box, v0 = 0.5 m/s, beta from the Di Felice law at the bed's slip.
//
// Closed form. In the bed the steady, uniform gas of model A balances pressure and drag,
//   0 = -eps dP/dy + beta (u_s - u),   u = v0 / eps (continuity),  u_s = 0,
// and with beta = beta_p phi / V_p (n = phi / V_p particles per volume, each with
// F_d = beta_p (u - u_s)):
//   dP/dy = -beta u / eps = -n F_d / eps = -phi F_d / (eps V_p).
// F_d is evaluated from the drag-coefficient form of the law, beta_p from its
// singularity-free form: two independent routes to the same force.
//
// Tolerance 0.5% (the issue's): in the bed's interior the discrete balance is the one
// above exactly (uniform eps and beta, no convection); the only departure is the no-slip
// wall's viscous drag, mu u / (h^2/2) against beta u, i.e. 2 mu / (beta h^2) ~ 3e-4 on the
// wall columns, which shifts the cross-section mean by less than that. Measured over
// layers 4..14 to stay clear of the inlet and the bed surface (3 layers).
TEST(MacBed, SteadyPressureGradientMatchesDiFeliceClosedForm) {
  const double v0 = 0.5, eps = 0.4, d = 2e-3;
  fluid::Setup s = paper_box(10, v0);
  const double rho = s.gas.density, eta = s.gas.viscosity;
  const double w = v0 / eps;  // interstitial slip [m/s]
  const double vp = std::numbers::pi * d * d * d / 6.0;
  const double beta = test_util::di_felice_beta_p(rho, eta, d, eps, w) * (1.0 - eps) / vp;
  const double expected =
      -(1.0 - eps) * test_util::di_felice_force(rho, eta, d, eps, w) / (eps * vp);

  Mac m(s);
  const Exchange ex = bed_exchange(s.grid, eps, beta, 0.2);
  double t = 0.0;
  const double dt = 1e-3;
  for (int n = 0; n < 100; ++n, t += dt) m.advance(t, dt, ex);
  const double g = bed_gradient(m, s.grid, 4, 14);
  EXPECT_NEAR(g / expected, 1.0, 5e-3) << "dP/dy " << g << " Pa/m, closed form " << expected;
  // The cell-centre gradient the coupler reads agrees with the layer differences (same
  // 0.5% argument) and the gas in the bed moves at v0 / eps (the wall columns move
  // slightly slower, the core slightly faster: 0.5%).
  const std::size_t c = s.grid.index(5, 8, 5);
  EXPECT_NEAR(m.fields().pressure_gradient[c].y / expected, 1.0, 5e-3);
  EXPECT_NEAR(m.fields().velocity[c].y / w, 1.0, 5e-3);
}

// The discrete steady state does not depend on the step: the implicit exchange and the
// exact pressure equation leave no splitting term (fluid/projection.hpp). The two runs
// differ only by the approach to the steady state, which after 0.2 s in a bed with a
// relaxation time eps rho / beta ~ 3e-4 s and gas above that is 0.1 m of developing duct
// flow is far below the pressure solve's 1e-10 tolerance in relative terms; 1e-6 leaves room
// for the small-amplitude slow viscous adjustment above the bed.
TEST(MacBed, SteadyStateIndependentOfTimeStep) {
  fluid::Setup s = paper_box(10, 0.5);
  s.pressure_tolerance = 1e-10;
  const Exchange ex = bed_exchange(s.grid, 0.4, 1.4e3, 0.2);
  double g[2];
  for (int r = 0; r < 2; ++r) {
    Mac m(s);
    const double dt = r == 0 ? 1e-3 : 2e-3;
    double t = 0.0;
    for (int n = 0; n < static_cast<int>(0.4 / dt); ++n, t += dt) m.advance(t, dt, ex);
    g[r] = bed_gradient(m, s.grid, 4, 14);
  }
  EXPECT_NEAR(g[1] / g[0], 1.0, 1e-6);
}

// Explicit exchange (the comparison option): beta dt / (rho eps) = 1.4e3 * 1e-3 / 0.48 =
// 2.9 > 2 at the fluid step of the paper's beds, so it is refused with RunError instead of
// blowing up; at dt = 1e-4 (0.29) it runs and reaches the implicit scheme's steady
// gradient (same discrete balance; 1e-6 as above).
TEST(MacBed, ExplicitExchangeIsRefusedWhereUnstableAndAgreesWhereStable) {
  fluid::Setup s = paper_box(10, 0.5);
  s.pressure_tolerance = 1e-10;
  const Exchange ex = bed_exchange(s.grid, 0.4, 1.4e3, 0.2);
  fluid::Setup se = s;
  se.implicit_exchange = false;
  {
    Mac m(se);
    EXPECT_THROW(m.advance(0.0, 1e-3, ex), RunError);
  }
  const double dt = 1e-4;
  Mac mi(s), me(se);
  double t = 0.0;
  for (int n = 0; n < 300; ++n, t += dt) {
    mi.advance(t, dt, ex);
    me.advance(t, dt, ex);
  }
  EXPECT_NEAR(bed_gradient(me, s.grid, 4, 14) / bed_gradient(mi, s.grid, 4, 14), 1.0, 1e-6);
}

// A pressure solve that cannot converge (one iteration, tolerance 1e-14) throws RunError
// naming the step and its time.
TEST(MacBed, NonConvergedPressureSolveThrowsNamingTheStep) {
  fluid::Setup s = paper_box(10, 0.5);
  s.max_iterations = 1;
  s.pressure_tolerance = 1e-14;
  Mac m(s);
  const Exchange ex = bed_exchange(s.grid, 0.4, 1.4e3, 0.2);
  try {
    m.advance(0.25, 1e-3, ex);
    FAIL() << "expected RunError";
  } catch (const RunError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("fluid step 1"), std::string::npos) << what;
    EXPECT_NE(what.find("t = 0.25 s"), std::string::npos) << what;
    EXPECT_NE(what.find("did not converge"), std::string::npos) << what;
  }
}

// Bad exchanges are refused with RunError naming the cell (a coupling invariant broke).
TEST(MacBed, ExchangeOutOfRangeIsRefused) {
  fluid::Setup s = paper_box(4, 0.5);
  Mac m(s);
  Exchange ex = bed_exchange(s.grid, 0.4, 1.4e3, 0.2);
  ex.porosity[7] = 0.0;
  EXPECT_THROW(m.advance(0.0, 1e-3, ex), RunError);
  ex = bed_exchange(s.grid, 0.4, 1.4e3, 0.2);
  ex.beta.pop_back();
  EXPECT_THROW(m.advance(0.0, 1e-3, ex), RunError);
}

}  // namespace
}  // namespace cgc::fluid
