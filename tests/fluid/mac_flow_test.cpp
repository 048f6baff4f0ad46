// The `mac` model without a bed: uniform flow, an accelerating inflow, laminar channel
// flow, and discrete continuity with a porosity field that changes in time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fluid/mac.hpp"
#include "fluid_test_util.hpp"

namespace cgc::fluid {
namespace {

using test_util::bed_exchange;
using test_util::paper_box;

// An empty box (eps = 1, beta = 0) with free-slip side walls carries the uniform inflow
// unchanged: u = (0, v0, 0) and P = 0 everywhere. The exact discrete solution is
// representable, so the only error is round-off and the pressure solve's 1e-12 relative
// residual: 1e-9 of v0 and 1e-9 Pa are far above either and far below any scheme error.
TEST(MacEmpty, CarriesUniformFlowUnchanged) {
  const double v0 = 0.7;
  fluid::Setup s = paper_box(6, v0);
  s.wall_x = s.wall_z = Wall::free_slip;
  s.pressure_tolerance = 1e-12;
  Mac m(s);
  const Exchange ex = bed_exchange(s.grid, 1.0, 0.0, -1.0);
  double t = 0.0;
  for (int n = 0; n < 20; ++n, t += 1e-3) m.advance(t, 1e-3, ex);
  for (std::size_t c = 0; c < s.grid.cells(); ++c) {
    const Vec3 u = m.fields().velocity[c];
    ASSERT_NEAR(u.x, 0.0, 1e-9 * v0);
    ASSERT_NEAR(u.y, v0, 1e-9 * v0);
    ASSERT_NEAR(u.z, 0.0, 1e-9 * v0);
    ASSERT_NEAR(m.fields().pressure[c], 0.0, 1e-9);
    ASSERT_NEAR(m.fields().pressure_gradient[c].y, 0.0, 1e-9);
  }
}

// The inflow may change during a run: a ramp v0(t) = 0.2 + 4 t m/s accelerates the whole
// column uniformly, so the modified pressure carries exactly that acceleration,
// dP/dy = -rho dv0/dt (linear in y, which the scheme represents exactly), and the gas
// moves at v0(t). Same round-off bounds as above, relative to rho dv0/dt = 4.8 Pa/m.
TEST(MacEmpty, RampedInflowGivesTheAccelerationPressure) {
  fluid::Setup s = paper_box(6, 0.0);
  s.inflow.points = {{0.0, 0.2}, {1.0, 4.2}};
  s.wall_x = s.wall_z = Wall::free_slip;
  s.pressure_tolerance = 1e-12;
  Mac m(s);
  const Exchange ex = bed_exchange(s.grid, 1.0, 0.0, -1.0);
  double t = 0.0;
  const double dt = 1e-3;
  for (int n = 0; n < 10; ++n, t += dt) m.advance(t, dt, ex);
  const double expected = -s.gas.density * 4.0;
  for (std::size_t c = 0; c < s.grid.cells(); ++c) {
    ASSERT_NEAR(m.fields().pressure_gradient[c].y, expected, 1e-8 * std::abs(expected));
    ASSERT_NEAR(m.fields().velocity[c].y, s.inflow.at(t), 1e-9);
  }
}

// Plane Poiseuille flow: no-slip plates at x = 0 and x = W = 1 cm, free-slip in z (one
// cell), uniform inflow v0 = 1 cm/s at the base of a channel 4 W long, Re = rho v0 W / mu
// = 6.7. The developed profile is u(x) = 6 v0 x (W - x) / W^2 with dP/dy = -12 mu v0 / W^2
// (e.g. White, Viscous Fluid Flow, 3rd ed., sec. 3-3).
//
// Tolerance 1% of the peak velocity 1.5 v0 (the issue's), checked at y = 3 W. The errors
// there: (a) entrance development, which decays within about (0.6 + 0.05 Re) W ~ W of the
// inlet; (b) the transient, whose slowest mode decays as exp(-pi^2 mu t / (rho W^2)) and
// has fallen to 3e-4 of its start after t = 5 s; (c) the second-order central viscous
// fluxes with the wall half a cell from the first velocity, O((h/W)^2) with h = W / 24.
TEST(MacChannel, DevelopsThePlanePoiseuilleProfile) {
  const double W = 0.01, v0 = 0.01;
  fluid::Setup s;
  s.grid.nx = 24;
  s.grid.ny = 96;
  s.grid.nz = 1;
  s.grid.lo = {0.0, 0.0, 0.0};
  s.grid.hi = {W, 4.0 * W, W / 24.0};
  s.inflow.points = {{0.0, v0}};
  s.wall_x = Wall::no_slip;
  s.wall_z = Wall::free_slip;
  Mac m(s);
  const Exchange ex = bed_exchange(s.grid, 1.0, 0.0, -1.0);
  const double dt = 2e-3;  // growth factor ~0.8: explicit viscous limit h^2 rho / (4 mu) = 2.9 ms
  double t = 0.0;
  for (int n = 0; n < 2500; ++n, t += dt) m.advance(t, dt, ex);
  const int j = 72;  // y = 3 W
  const double h = W / 24.0;
  double worst = 0.0;
  for (int i = 0; i < 24; ++i) {
    const double x = (i + 0.5) * h;
    const double exact = 6.0 * v0 * x * (W - x) / (W * W);
    worst = std::max(worst, std::abs(m.fields().velocity[s.grid.index(i, j, 0)].y - exact));
  }
  EXPECT_LT(worst, 0.01 * 1.5 * v0) << "max deviation " << worst << " m/s";
  // The developed pressure gradient, across the channel's core (1% as above).
  const double dpdy = -12.0 * s.gas.viscosity * v0 / (W * W);
  EXPECT_NEAR(m.fields().pressure_gradient[s.grid.index(12, j, 0)].y / dpdy, 1.0, 0.01);
}

// Discrete continuity with a porosity field that moves: a dense blob (eps down to 0.4)
// with its drag travels up through a bed at eps 0.55 while its amplitude pulses, so
// d(eps)/dt reaches ~10 1/s. The test sums the outward superficial face fluxes of every
// cell itself and adds the porosity change:
//   D_c = sum_faces A eps_f u_f . n / V + (eps^{n+1} - eps^n) / dt    [1/s]
// D_c is the pressure equation's residual divided by V, bounded by tol |b|_2 / V with
// |b|_2 <= sqrt(N) max|b_c|; with tol = 1e-11, N = 3000 and b_c / V of the order of
// v0 / h + |d eps/dt| ~ 80 1/s that is ~5e-8 1/s: 1e-6 1/s stands for "solver tolerance",
// against |d eps/dt| ~ 10 1/s that leaving out the porosity change would leave.
TEST(MacContinuity, DivergenceStaysAtSolverToleranceWhilePorosityChanges) {
  fluid::Setup s = paper_box(10, 0.5);
  s.pressure_tolerance = 1e-11;
  Mac m(s);
  const Grid& g = s.grid;
  const MacGrid& mg = m.mac_grid();
  Exchange ex = bed_exchange(g, 0.55, 800.0, 0.2);
  std::vector<double> eps_old;
  double worst = 0.0, max_rate = 0.0;
  double t = 0.0;
  const double dt = 1e-3;
  for (int n = 0; n < 40; ++n, t += dt) {
    const double tc = t + dt;
    const double yc = 0.05 + 1.0 * tc, amp = 0.15 * (1.0 + 0.5 * std::sin(60.0 * tc));
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const double x = (i + 0.5) * 0.01, y = (j + 0.5) * 0.01, z = (k + 0.5) * 0.01;
          const double r2 =
              ((x - 0.05) * (x - 0.05) + (y - yc) * (y - yc) + (z - 0.04) * (z - 0.04)) /
              (0.02 * 0.02);
          const std::size_t c = g.index(i, j, k);
          const double base = y < 0.2 ? 0.55 : 1.0;
          ex.porosity[c] = base - amp * std::exp(-r2);
          ex.beta[c] = 800.0 * (1.0 - ex.porosity[c]) / 0.45;
        }
    m.advance(t, dt, ex);
    if (n > 0) {
      const auto& u = m.face_velocity();
      const auto& ef = m.face_porosity();
      for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
          for (int i = 0; i < g.nx; ++i) {
            const std::size_t c = g.index(i, j, k);
            const double rate = (ex.porosity[c] - eps_old[c]) / dt;
            double out = 0.0;
            for (int a = 0; a < 3; ++a) {
              const FaceFamily& f = mg.faces[static_cast<std::size_t>(a)];
              std::array<int, 3> lo{i, j, k}, hi{i, j, k};
              hi[static_cast<std::size_t>(a)] += 1;
              const auto A = mg.area[static_cast<std::size_t>(a)];
              const auto& ua = u[static_cast<std::size_t>(a)];
              const auto& ea = ef[static_cast<std::size_t>(a)];
              out += A * (ea[f.index(hi)] * ua[f.index(hi)] - ea[f.index(lo)] * ua[f.index(lo)]);
            }
            worst = std::max(worst, std::abs(out / mg.volume + rate));
            max_rate = std::max(max_rate, std::abs(rate));
          }
    }
    eps_old = ex.porosity;
  }
  EXPECT_GT(max_rate, 5.0);  // the porosity really changes
  EXPECT_LT(worst, 1e-6) << "largest continuity defect " << worst << " 1/s";
}

}  // namespace
}  // namespace cgc::fluid
