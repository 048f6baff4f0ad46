#pragma once
// Helpers of the fluid_core tests: setups, exchanges and the Di Felice drag law written
// out from DESIGN.md (independently of the coupler's implementation).
#include <cmath>
#include <numbers>

#include "fluid/model.hpp"

namespace cgc::fluid::test_util {

/// The paper's box (0.1 x 0.3 x 0.1 m) with n x 3n x n cells, steady inflow `v0` [m/s].
inline Setup paper_box(int n, double v0) {
  Setup s;
  s.grid.nx = n;
  s.grid.ny = 3 * n;
  s.grid.nz = n;
  s.grid.lo = {0.0, 0.0, 0.0};
  s.grid.hi = {0.1, 0.3, 0.1};
  s.inflow.points = {{0.0, v0}};
  return s;
}

/// An exchange with porosity `eps` and coefficient `beta` [kg/(m^3 s)] in the cells below
/// `bed_top` [m] (by cell centre), empty gas (1, 0) above, solids at rest.
inline Exchange bed_exchange(const Grid& g, double eps, double beta, double bed_top) {
  Exchange ex;
  const std::size_t n = g.cells();
  ex.porosity.assign(n, 1.0);
  ex.beta.assign(n, 0.0);
  ex.solid_velocity.assign(n, Vec3{});
  const double hy = g.spacing().y;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (g.lo.y + (j + 0.5) * hy < bed_top) {
          ex.porosity[g.index(i, j, k)] = eps;
          ex.beta[g.index(i, j, k)] = beta;
        }
  return ex;
}

/// Cross-section mean of a cell scalar over layer j.
template <typename F>
double layer_mean(const Grid& g, int j, F&& value_of_cell) {
  double s = 0.0;
  for (int k = 0; k < g.nz; ++k)
    for (int i = 0; i < g.nx; ++i) s += value_of_cell(g.index(i, j, k));
  return s / (static_cast<double>(g.nx) * g.nz);
}

/// Di Felice (1994) exponent chi(Re) (DESIGN.md).
inline double di_felice_chi(double re) {
  const double a = 1.5 - std::log10(re);
  return 3.7 - 0.65 * std::exp(-a * a / 2.0);
}

/// Di Felice per-particle coefficient beta_p [kg/s] in its singularity-free form:
/// (pi/8) eta d (0.63 sqrt(Re) + 4.8)^2 eps^(1 - chi), Re = rho d eps w / eta.
inline double di_felice_beta_p(double rho, double eta, double d, double eps, double w) {
  const double re = rho * d * eps * w / eta;
  const double s = 0.63 * std::sqrt(re) + 4.8;
  return std::numbers::pi / 8.0 * eta * d * s * s * std::pow(eps, 1.0 - di_felice_chi(re));
}

/// Di Felice drag force [N] in its drag-coefficient form:
/// 1/2 C_d0 rho A U_s^2 eps^-chi, C_d0 = (0.63 + 4.8 / sqrt(Re))^2, U_s = eps w.
inline double di_felice_force(double rho, double eta, double d, double eps, double w) {
  const double us = eps * w;
  const double re = rho * d * us / eta;
  const double c = 0.63 + 4.8 / std::sqrt(re);
  const double area = std::numbers::pi * d * d / 4.0;
  return 0.5 * c * c * rho * area * us * us * std::pow(eps, -di_felice_chi(re));
}

}  // namespace cgc::fluid::test_util
