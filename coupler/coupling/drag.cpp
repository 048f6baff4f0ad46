#include "coupling/drag.hpp"

#include <cmath>
#include <numbers>

namespace cgc::coupling {
namespace {

constexpr double kPi = std::numbers::pi;

// Single sphere in unbounded gas (porosity ignored), Dalla Valle (1948) C_d0:
// F = 1/2 C_d0 rho A w^2 with Re = rho d w / eta. Written without the 1/sqrt(Re)
// singularity: beta_p = (pi/8) eta d (0.63 sqrt(Re) + 4.8)^2.
double single_sphere_dalla_valle(const DragState& s, const GasProps& g) {
  const double re = g.density * s.diameter * s.slip / g.viscosity;
  const double a = 0.63 * std::sqrt(re) + 4.8;
  return kPi / 8.0 * g.viscosity * s.diameter * a * a;
}

// Single sphere, Schiller & Naumann (1935): C_d = 24/Re (1 + 0.15 Re^0.687), 0.44 above
// Re = 1000. beta_p = 3 pi eta d (1 + 0.15 Re^0.687) below, 1/2 0.44 rho A w above.
double single_sphere_schiller_naumann(const DragState& s, const GasProps& g) {
  const double re = g.density * s.diameter * s.slip / g.viscosity;
  if (re < 1000.0) return 3.0 * kPi * g.viscosity * s.diameter * (1.0 + 0.15 * std::pow(re, 0.687));
  return 0.5 * 0.44 * g.density * kPi / 4.0 * s.diameter * s.diameter * s.slip;
}

}  // namespace

double dalla_valle_cd(double reynolds) {
  const double a = 0.63 + 4.8 / std::sqrt(reynolds);
  return a * a;
}

const Registry<DragLaw>& drag_laws() {
  static const Registry<DragLaw> registry = [] {
    Registry<DragLaw> r;
    r.add("single_sphere_dalla_valle",
          [] { return DragLaw{&single_sphere_dalla_valle, "Dalla Valle (1948), C_d0 at eps = 1"}; });
    r.add("single_sphere_schiller_naumann",
          [] { return DragLaw{&single_sphere_schiller_naumann, "Schiller & Naumann (1935)"}; });
    return r;
  }();
  return registry;
}

}  // namespace cgc::coupling
