#pragma once
// Drag laws (DESIGN.md "Drag laws to offer"). Every law gives the per-particle drag
// coefficient beta_p [kg/s] of one sphere, so that F_d = beta_p (u_gas - v_p); the gas
// side can then treat the exchange implicitly. The coarse-grain scaling lives in
// coarse_grain.hpp, not inside the laws.
#include <string>

#include "core/registry.hpp"

namespace cgc::coupling {

struct GasProps {
  double density = 1.2;       ///< rho_g [kg/m^3]
  double viscosity = 1.8e-5;  ///< eta [Pa s]
};

/// Local state a drag law sees for one particle.
struct DragState {
  double diameter = 0.0;  ///< d the law is evaluated at [m] (the fine diameter for coarse grains)
  double porosity = 1.0;  ///< eps in (0, 1]
  double slip = 0.0;      ///< interstitial slip |u_gas - v_p| [m/s]
};

/// beta_p [kg/s] of one sphere of diameter state.diameter.
using DragFn = double (*)(const DragState& state, const GasProps& gas);

struct DragLaw {
  DragFn beta_p = nullptr;
  const char* reference = "";  ///< literature source of the correlation
};

/// The drag laws by scene name (`coupling.drag_law`).
const Registry<DragLaw>& drag_laws();

/// Dalla Valle's single-sphere drag coefficient C_d0 = (0.63 + 4.8 / sqrt(Re))^2.
double dalla_valle_cd(double reynolds);

}  // namespace cgc::coupling
