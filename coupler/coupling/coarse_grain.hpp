#pragma once
// The coarse-grain model of PAPER.md §1, in one place. A coarse particle of diameter d_c
// stands for kappa = (d_c/d_f)^3 fine particles of diameter d_f. Its drag uses the fine
// diameter's drag coefficient C_d{d_f}, the coarse projected area, and the factor
// s = d_c/d_f. Since beta_p scales as C_d A w, this is beta_p{d_f} (d_c/d_f)^2 s =
// kappa beta_p{d_f}: the coarse particle accelerates exactly like one fine particle.
#include "coupling/drag.hpp"

namespace cgc::coupling {

/// A particle's coarse-grain identity. A resolved particle has d_fine == d_particle.
struct CoarseGrain {
  double d_particle = 0.0;  ///< simulated (coarse) diameter d_c [m]
  double d_fine = 0.0;      ///< represented (fine) diameter d_f [m]

  double s() const { return d_particle / d_fine; }
  double kappa() const { const double r = s(); return r * r * r; }
};

/// beta_p [kg/s] of a (coarse) particle: the law at d_f with porosity and slip, times the
/// area ratio (d_c/d_f)^2 and the coarse-grain factor s.
inline double coarse_beta(const DragLaw& law, const CoarseGrain& cg, double porosity,
                          double slip, const GasProps& gas) {
  const double s = cg.s();
  const double fine = law.beta_p(DragState{cg.d_fine, porosity, slip}, gas);
  return fine * (s * s) * s;
}

}  // namespace cgc::coupling
