#pragma once
// The gas momentum equation of the `mac` model on the faces of the staggered grid: the
// exchange mapped to faces, and the predictor that carries everything except the pressure.
//
// Model A of Gidaspow (1994, "Multiphase Flow and Fluidization", ch. 2), in the advective
// form that the continuity equation makes equivalent to the conservative one:
//
//   rho_g eps (du/dt + (u.grad) u) = -eps grad P + div(eps mu grad u) + beta (u_s - u)
//
// with u the interstitial velocity and P = p - rho_g g.x the modified pressure (gravity
// folded into P). The viscous stress keeps its Laplacian part div(eps mu grad u): the
// dropped parts (the transpose and -2/3 (div u) I, Kuipers et al. 1992, Chem. Eng. Sci. 47,
// 1913) are proportional to the gradients of eps and div u, nonzero only where the
// porosity varies, and there the viscous stress is about mu / (beta h^2) ~ 1e-3 of the drag.
#include "fluid/mac_grid.hpp"
#include "fluid/model.hpp"

namespace cgc::fluid {

/// The cell-centred exchange of one step on the faces.
struct FaceExchange {
  FaceArrays porosity;  ///< eps at the faces
  FaceArrays beta;      ///< exchange coefficient at the faces [kg/(m^3 s)]
  FaceArrays source;    ///< beta u_s at the faces (the face's own component) [kg/(m^2 s^2)]
};

/// Maps the cell exchange to faces: each face value is the mean of its two cells (the
/// one cell on a boundary face). The arithmetic mean is the exchange integrated over the
/// face's control volume, which is half in each cell; beta u_s is averaged as a product so
/// that the face exchange force is the mean of the two cells' forces.
void exchange_to_faces(const MacGrid& mg, const Exchange& ex, FaceExchange& out);

/// The physical constants and switches of the momentum equation.
struct MomentumOptions {
  double density = 1.2;           ///< gas density rho_g [kg/m^3]
  double viscosity = 1.8e-5;      ///< dynamic viscosity mu [Pa s]
  bool convection = true;         ///< include rho eps (u.grad) u
  bool implicit_exchange = true;  ///< beta at the new time level
  Wall wall_x = Wall::no_slip;    ///< side walls normal to x
  Wall wall_z = Wall::no_slip;    ///< side walls normal to z
};

/// True where family `axis` has a face whose velocity the momentum equation determines:
/// interior faces and the outlet (y = hi); walls and the inlet are prescribed.
inline bool solved_face(const MacGrid& mg, int axis, int index_along_axis) {
  const int n = mg.n[static_cast<std::size_t>(axis)];
  if (axis == 1) return index_along_axis >= 1 && index_along_axis <= n;
  return index_along_axis >= 1 && index_along_axis <= n - 1;
}

/// The predictor: for every solved face, the implicit coefficient
/// a = rho eps / dt + beta (without beta for the explicit exchange) [kg/(m^3 s)] and the
/// pressure-free velocity uhat = (rho eps / dt u^n + E^n + beta u_s) / a [m/s], E being
/// the explicit convection and viscous terms (first-order upwind convection, central
/// viscous fluxes; walls by ghost values: no-slip -u, free-slip u; inlet tangential 0,
/// outlet zero gradient). The new velocity is then u = uhat - (eps / a) grad P.
/// Prescribed faces get uhat = 0 and a = 1. Returns the largest growth factor of the
/// explicit part in the max norm, (|1 - W_self - B_e| + W_nb) / (1 + B_i): W_nb the sum of
/// the update's weights on the neighbours (upwind convection dt |u_e| / h_e, viscous
/// dt mu eps_+- / (rho eps h_e^2)), W_self the weight taken from the face itself (the same
/// plus (1 - g) times that of a ghost neighbour of value g u), B = beta dt / (rho eps) on
/// the explicit (e) or the implicit (i) side. The step does not amplify while it is <= 1.
/// `worst`, when given, receives the face of the largest factor.
struct WorstFace {
  int axis = 0;          ///< 0 x, 1 y, 2 z
  std::array<int, 3> face{0, 0, 0};  ///< its (i, j, k) in its family
};
double predict(const MacGrid& mg, const MomentumOptions& opt, double dt, const FaceArrays& u,
               const FaceExchange& fx, FaceArrays& uhat, FaceArrays& a, WorstFace* worst = nullptr);

}  // namespace cgc::fluid
