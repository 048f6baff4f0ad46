// Fixed-bed check (PAPER.md §4): the drag balance of a bed at rest gives Ergun's pressure
// gradient, at the paper's conditions: d = 2 to 6 mm, eps 0.38 to 0.42, superficial v0 0.2
// to 1.0 m/s (all below lift-off, about 5.9e3 Pa/m), rho_g 1.2, eta 1.8e-5.
//
// The balance is model A's (DESIGN.md "Gas equations in model A form"): the gas feels
// -eps grad p and the exchange, so at rest eps |dp/dy| = n_p F_d with n_p = phi / V_p, i.e.
// |dp/dy| = n_p F_d / eps. Equivalently the bed carries drag plus -V_p grad p per particle,
// n_p (F_d + V_p |dp/dy|) = |dp/dy|. Without the 1/eps the balance gives eps times Ergun
// (0.38 to 0.42 of it) for every model-A law; Gidaspow, whose dense branch *is* Ergun
// written per volume (beta w = eps |dp/dy|_Ergun), shows it exactly (test below).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "coupling/drag.hpp"

namespace cgc::coupling {
namespace {

constexpr double kPi = std::numbers::pi;
const GasProps kAir{1.2, 1.8e-5};

// Ergun (1952) as PAPER.md §4 writes it [Pa/m].
double ergun(double d, double eps, double v0) {
  const double rho = kAir.density, eta = kAir.viscosity;
  return rho * v0 * v0 / d * (1 - eps) / (eps * eps * eps) * (150 * eta * (1 - eps) / (rho * v0 * d) + 1.75);
}

// Model-A fixed-bed pressure gradient from a law [Pa/m].
double bed_gradient(const DragLaw& law, double d, double eps, double v0) {
  const double w = v0 / eps;  // interstitial slip of the gas through the bed at rest
  const double vp = kPi * d * d * d / 6;
  const double n_p = (1 - eps) / vp;
  const double f_d = law.beta_p(DragState{d, eps, w}, kAir) * w;
  return n_p * f_d / eps;
}

const double kDiameters[] = {2e-3, 3e-3, 4e-3, 5e-3, 6e-3};
const double kPorosities[] = {0.38, 0.39, 0.40, 0.41, 0.42};
const double kVelocities[] = {0.2, 0.4, 0.6, 0.8, 1.0};

TEST(ErgunFixedBed, GidaspowIsErgun) {
  const DragLaw law = drag_laws().make("gidaspow", "f");
  for (double d : kDiameters)
    for (double eps : kPorosities)
      for (double v0 : kVelocities) {
        const double e = ergun(d, eps, v0);
        EXPECT_NEAR(bed_gradient(law, d, eps, v0), e, 1e-12 * e) << d << " " << eps << " " << v0;
        // The blend puts < 0.4% weight on Wen-Yu at eps <= 0.42, so within 1%.
        EXPECT_NEAR(bed_gradient(drag_laws().make("gidaspow_blended", "f"), d, eps, v0), e, 0.01 * e);
      }
}

TEST(ErgunFixedBed, WithoutOneOverEpsTheBalanceGivesEpsTimesErgun) {
  const DragLaw law = drag_laws().make("gidaspow", "f");
  for (double eps : kPorosities) {
    const double ratio = bed_gradient(law, 4e-3, eps, 0.6) * eps / ergun(4e-3, eps, 0.6);
    EXPECT_NEAR(ratio, eps, 1e-12);
  }
}

// Di Felice against Ergun: ratio of the bed pressure gradients (computed here and by an
// independent Python script), v0 = 0.2 0.4 0.6 0.8 1.0 m/s along each row:
//   eps 0.38 d 2 mm: 0.964 0.998 1.017 1.028 1.035    eps 0.40 d 2 mm: 0.933 0.961 0.973 0.980 0.984
//   eps 0.38 d 4 mm: 0.998 1.028 1.040 1.046 1.049    eps 0.40 d 4 mm: 0.961 0.980 0.986 0.988 0.988
//   eps 0.38 d 6 mm: 1.017 1.040 1.048 1.051 1.053    eps 0.40 d 6 mm: 0.973 0.986 0.988 0.988 0.987
//   eps 0.39 d 2 mm: 0.948 0.979 0.995 1.003 1.009    eps 0.42 d 2 mm: 0.906 0.927 0.935 0.937 0.938
//   eps 0.39 d 6 mm: 0.995 1.012 1.017 1.019 1.019    eps 0.42 d 6 mm: 0.935 0.938 0.935 0.931 0.927
// Di Felice is within 5% of Ergun for eps 0.38-0.40 (the paper's beds: packing 0.587-0.626)
// at particle Reynolds numbers Re = rho d v0 / eta from 50 to 300; outside that it drifts:
// up to 5.3% above at eps 0.38 and Re 320-400 (5-6 mm, v0 >= 0.8 m/s), 5-7% below at
// Re = 27-40 (2-3 mm, v0 = 0.2 m/s), and 4-9% below everywhere at eps = 0.41-0.42.
// This is the physics of the two correlations, not an implementation error (the law
// matches its literature form to 1e-12 in test_drag.cpp): per particle, Di Felice's total
// force scales as eps^-(chi+1) with chi = 3.1-3.7 (fitted to expanded beds and suspensions
// up to eps = 1), Ergun's as phi/eps^3 (viscous) and 1/eps^3 (inertial) (fitted to packed
// beds), so the ratio drifts roughly as eps^(2-chi) (-7% over eps 0.38 -> 0.42); and the
// Re-shapes of Dalla Valle's C_d0 and of 150/Re + 1.75 differ by a few percent.
TEST(ErgunFixedBed, DiFeliceNearErgun) {
  const DragLaw law = drag_laws().make("di_felice", "f");
  double lo = 10, hi = 0;
  for (double d : kDiameters)
    for (double eps : kPorosities)
      for (double v0 : kVelocities) {
        const double ratio = bed_gradient(law, d, eps, v0) / ergun(d, eps, v0);
        const double re = kAir.density * d * v0 / kAir.viscosity;
        std::printf("di_felice d=%.0f mm eps=%.2f v0=%.1f m/s Re=%5.1f dp/dy=%8.1f Pa/m  ratio to Ergun %.4f\n",
                    d * 1e3, eps, v0, re, bed_gradient(law, d, eps, v0), ratio);
        lo = std::min(lo, ratio);
        hi = std::max(hi, ratio);
        if (eps <= 0.40 + 1e-12 && re >= 50 && re <= 300) {
          EXPECT_NEAR(ratio, 1.0, 0.05) << d << " " << eps << " " << v0;
        }
        // Everywhere in the paper's range: within 10% (the documented drift above).
        EXPECT_NEAR(ratio, 1.0, 0.10) << d << " " << eps << " " << v0;
      }
  // Pin the envelope so that any change to the law shows up here.
  EXPECT_NEAR(lo, 0.9062, 5e-4);
  EXPECT_NEAR(hi, 1.0530, 5e-4);
}

}  // namespace
}  // namespace cgc::coupling
