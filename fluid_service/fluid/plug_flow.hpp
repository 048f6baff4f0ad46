#pragma once
// The `plug_flow` model: the gas of model A (fluid/mac.hpp) reduced to one dimension along
// y, for fixed beds and parameter sweeps. Each horizontal layer j of cells is one control
// volume with the layer-mean porosity eps_j and exchange coefficient beta_j, and the
// beta-weighted mean solid velocity u_s,j = mean(beta u_s,y) / beta_j (so that the layer's
// total exchange force beta_j (u - u_s,j) is the sum of its cells' forces at a common u).
//
//   continuity  superficial flux through the layer faces, from the inflow upwards:
//               U_0 = v0(t + dt),  U_{j+1} = U_j - h_y (eps_j^{n+1} - eps_j^n) / dt
//   momentum    the steady drag balance of model A on each face, without gas inertia:
//               eps_f dP/dy = -(beta_f u_f - (beta u_s)_f),  u_f = U_f / eps_f,
//               faces between layers carrying the means of their two layers, as the
//               `mac` model's faces do; P = 0 on the outlet face, half a layer above the
//               top layer's centre.
//
// On a laterally uniform bed this is the `mac` model's discrete steady state without its
// wall friction and convection, so the two agree to well within 1%. It neglects gas
// inertia (the relaxation time eps rho_g / beta ~ 3e-4 s is short next to a fluid step,
// and the Bernoulli term rho_g (u_bed^2 - u_free^2) / 2 is ~1 Pa against a bed pressure
// drop of ~1e3 Pa), viscous stress, wall friction and lateral flow. Fields are reported on
// the full grid, each layer uniform: velocity (0, (U_j + U_{j+1}) / (2 eps_j), 0) [m/s],
// pressure P_j [Pa], gradient (0, mean of the two faces' dP/dy, 0) [Pa/m] (the base face
// repeats the next one's, as in `mac`). StepReport is {0, 0}: nothing is iterated.
#include <memory>

#include "fluid/model.hpp"

namespace cgc::fluid {

/// Factory of the `plug_flow` model for the registry.
std::unique_ptr<Model> make_plug_flow(const Setup& setup);

}  // namespace cgc::fluid
