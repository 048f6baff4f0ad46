#pragma once
// Drag laws (DESIGN.md "Drag laws to offer"). Every law gives the per-particle drag
// coefficient beta_p [kg/s] of one sphere, so that F_d = beta_p (u_gas - v_p); the gas
// side can then treat the exchange implicitly. The coarse-grain scaling lives in
// coarse_grain.hpp, not inside the laws.
//
// Conventions shared by all laws (DESIGN.md notation):
//   eps  porosity, phi = 1 - eps solid fraction;
//   w    = |u_gas - v_p| the interstitial slip [m/s] (DragState::slip);
//   U_s  = eps w the superficial slip [m/s];
//   Re   = rho_g d U_s / eta, on the superficial slip, as every correlation here defines it;
//   V_p  = pi d^3 / 6, A = pi d^2 / 4.
// The laws are written for "model A" (the gas feels -eps grad p and the exchange, a
// particle feels the drag plus -V_p grad p). In a fixed bed the bed pressure gradient is
// then -dp/dy = n_p F_d / eps with n_p = phi / V_p.
//
// Preconditions (not clamped: a law never limits its arguments silently): d > 0,
// 0 < eps <= 1, w >= 0, gas density and viscosity > 0. Every law is finite at w = 0.
#include <string>

#include "core/registry.hpp"

namespace cgc::coupling {

/// Gas properties a drag law needs.
struct GasProps {
  double density = 1.2;       ///< rho_g [kg/m^3]
  double viscosity = 1.8e-5;  ///< eta, dynamic viscosity [Pa s]
};

/// Local state a drag law sees for one particle.
struct DragState {
  double diameter = 0.0;  ///< d the law is evaluated at [m] (the fine diameter for coarse grains)
  double porosity = 1.0;  ///< eps in (0, 1] [-]
  double slip = 0.0;      ///< interstitial slip w = |u_gas - v_p| [m/s]
};

/// beta_p [kg/s] of one sphere of diameter state.diameter.
using DragFn = double (*)(const DragState& state, const GasProps& gas);

/// A drag law: its function and where it comes from.
struct DragLaw {
  DragFn beta_p = nullptr;     ///< per-particle coefficient [kg/s]
  const char* reference = "";  ///< literature source of the correlation
};

/// The drag laws by scene name (`coupling.drag_law`): di_felice, gidaspow,
/// gidaspow_blended, beetstra, single_sphere_dalla_valle, single_sphere_schiller_naumann.
const Registry<DragLaw>& drag_laws();

/// Dalla Valle's single-sphere drag coefficient C_d0 = (0.63 + 4.8 / sqrt(Re))^2 [-]
/// (Dalla Valle 1948), Re > 0.
double dalla_valle_cd(double reynolds);

/// Di Felice's voidage exponent chi(Re) = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2) [-]
/// (Di Felice 1994, Int. J. Multiphase Flow 20:153); Re on the superficial slip, >= 0.
double di_felice_chi(double reynolds);

/// Reynolds number on the superficial slip, Re = rho_g d eps w / eta [-].
double superficial_reynolds(const DragState& state, const GasProps& gas);

/// Huilin & Gidaspow (2003) blending weight on the Wen-Yu branch,
/// phi_gs = 1/2 + arctan(262.5 (0.2 - phi)) / pi with phi = 1 - eps [-].
double huilin_gidaspow_weight(double porosity);

}  // namespace cgc::coupling
