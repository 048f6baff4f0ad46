#include "coupling/drag.hpp"

#include <cmath>
#include <numbers>

namespace cgc::coupling {
namespace {

constexpr double kPi = std::numbers::pi;

double sphere_volume(double d) { return kPi / 6.0 * d * d * d; }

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

// Di Felice (1994): F_d = 1/2 C_d0(Re) rho A U_s^2 eps^(-chi) with U_s = eps w. Since
// C_d0 U_s^2 = (0.63 sqrt(Re) + 4.8)^2 U_s^2 / Re = (0.63 sqrt(Re) + 4.8)^2 eta U_s / (rho d),
// beta_p = F_d / w = (pi/8) eta d (0.63 sqrt(Re) + 4.8)^2 eps^(1 - chi): no 1/sqrt(Re).
double di_felice(const DragState& s, const GasProps& g) {
  const double re = superficial_reynolds(s, g);
  const double a = 0.63 * std::sqrt(re) + 4.8;
  // eps^(1-chi) as exp((1-chi) ln eps): one log and one exp instead of pow (hot path).
  return kPi / 8.0 * g.viscosity * s.diameter * a * a *
         std::exp((1.0 - di_felice_chi(re)) * std::log(s.porosity));
}

// Ergun (1952) as used by Gidaspow (1994): per volume
// beta = 150 phi^2 eta / (eps d^2) + 1.75 phi rho w / d [kg/(m^3 s)];
// per particle beta_p = beta V_p / phi (one factor phi cancels, so eps = 1 is regular).
double ergun_beta_p(const DragState& s, const GasProps& g) {
  const double d = s.diameter;
  const double phi = 1.0 - s.porosity;
  return sphere_volume(d) *
         (150.0 * phi * g.viscosity / (s.porosity * d * d) + 1.75 * g.density * s.slip / d);
}

// Wen & Yu (1966) as used by Gidaspow (1994): per volume
// beta = 3/4 C_d eps phi rho w eps^(-2.65) / d, C_d Schiller-Naumann on Re = rho d eps w / eta.
// Below Re = 1000, C_d w = 24 eta / (rho d eps) (1 + 0.15 Re^0.687), so per particle
// beta_p = 3 pi eta d eps^(-2.65) (1 + 0.15 Re^0.687) (Stokes drag at eps = 1, Re -> 0);
// above, beta_p = V_p 3/4 0.44 rho w eps^(-1.65) / d.
double wen_yu_beta_p(const DragState& s, const GasProps& g) {
  const double re = superficial_reynolds(s, g);
  const double d = s.diameter;
  if (re < 1000.0)
    return 3.0 * kPi * g.viscosity * d * std::pow(s.porosity, -2.65) * (1.0 + 0.15 * std::pow(re, 0.687));
  return sphere_volume(d) * 0.75 * 0.44 * g.density * s.slip * std::pow(s.porosity, -1.65) / d;
}

// Gidaspow (1994): Ergun for eps <= 0.8, Wen-Yu above (discontinuous at 0.8 by design).
double gidaspow(const DragState& s, const GasProps& g) {
  return s.porosity <= 0.8 ? ergun_beta_p(s, g) : wen_yu_beta_p(s, g);
}

// Huilin & Gidaspow (2003): the two Gidaspow branches blended by an arctan weight,
// beta = (1 - phi_gs) beta_Ergun + phi_gs beta_WenYu.
double gidaspow_blended(const DragState& s, const GasProps& g) {
  const double w = huilin_gidaspow_weight(s.porosity);
  return (1.0 - w) * ergun_beta_p(s, g) + w * wen_yu_beta_p(s, g);
}

// Beetstra, van der Hoef & Kuipers (2007), AIChE J. 53:489, drag only (the mean pressure
// gradient part excluded, i.e. model A): beta_p = 3 pi eta d eps F(phi, Re) with
// F = 10 phi/eps^2 + eps^2 (1 + 1.5 sqrt(phi))
//   + 0.413 Re / (24 eps^2) (1/eps + 3 eps phi + 8.4 Re^-0.343) / (1 + 10^(3 phi) Re^-p),
// p = (1 + 4 phi)/2. The last term is multiplied through by Re^p so that it is regular
// at Re = 0: 0.413 / (24 eps^2) (A Re^(1+p) + 8.4 Re^(1+p-0.343)) / (Re^p + 10^(3 phi)).
double beetstra(const DragState& s, const GasProps& g) {
  const double eps = s.porosity;
  const double phi = 1.0 - eps;
  const double re = superficial_reynolds(s, g);
  const double p = 0.5 * (1.0 + 4.0 * phi);
  const double re_p = std::pow(re, p);
  const double a = 1.0 / eps + 3.0 * eps * phi;
  const double inertial = 0.413 / (24.0 * eps * eps) *
                          (a * re * re_p + 8.4 * std::pow(re, 1.0 + p - 0.343)) /
                          (re_p + std::pow(10.0, 3.0 * phi));
  const double f = 10.0 * phi / (eps * eps) + eps * eps * (1.0 + 1.5 * std::sqrt(phi)) + inertial;
  return 3.0 * kPi * g.viscosity * s.diameter * eps * f;
}

}  // namespace

double dalla_valle_cd(double reynolds) {
  const double a = 0.63 + 4.8 / std::sqrt(reynolds);
  return a * a;
}

double di_felice_chi(double reynolds) {
  const double x = 1.5 - std::log(reynolds) * (1.0 / std::numbers::ln10);  // +inf at Re = 0: chi -> 3.7
  return 3.7 - 0.65 * std::exp(-0.5 * x * x);
}

double superficial_reynolds(const DragState& state, const GasProps& gas) {
  return gas.density * state.diameter * state.porosity * state.slip / gas.viscosity;
}

double huilin_gidaspow_weight(double porosity) {
  return 0.5 + std::atan(150.0 * 1.75 * (0.2 - (1.0 - porosity))) / kPi;
}

const Registry<DragLaw>& drag_laws() {
  static const Registry<DragLaw> registry = [] {
    Registry<DragLaw> r;
    r.add("di_felice",
          [] { return DragLaw{&di_felice, "Di Felice (1994), Int. J. Multiphase Flow 20:153-159"}; });
    r.add("gidaspow", [] {
      return DragLaw{&gidaspow, "Gidaspow (1994), Multiphase Flow and Fluidization: Ergun (1952) "
                                "for eps <= 0.8, Wen & Yu (1966) above"};
    });
    r.add("gidaspow_blended", [] {
      return DragLaw{&gidaspow_blended,
                     "Huilin & Gidaspow (2003), Ind. Eng. Chem. Res. 42:2390 (arctan blend)"};
    });
    r.add("beetstra", [] {
      return DragLaw{&beetstra, "Beetstra, van der Hoef & Kuipers (2007), AIChE J. 53:489-501"};
    });
    r.add("single_sphere_dalla_valle",
          [] { return DragLaw{&single_sphere_dalla_valle, "Dalla Valle (1948), C_d0 at eps = 1"}; });
    r.add("single_sphere_schiller_naumann",
          [] { return DragLaw{&single_sphere_schiller_naumann, "Schiller & Naumann (1935)"}; });
    return r;
  }();
  return registry;
}

}  // namespace cgc::coupling
