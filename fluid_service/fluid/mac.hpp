#pragma once
// The `mac` model: volume-averaged incompressible gas flow through a porous bed, "model A"
// (Gidaspow 1994; Kuipers et al. 1992), by finite volumes on a staggered MAC grid over the
// grid box.
//
//   continuity  d(eps)/dt + div(eps u) = 0
//   momentum    rho_g eps (du/dt + (u.grad) u) = -eps grad P + div(eps mu grad u) + beta (u_s - u)
//
// u interstitial gas velocity, P modified pressure (p - rho_g g.x, 0 on the outlet).
// Boundaries: superficial inflow v0(t) along +y over the base (y = lo), outflow at P = 0
// over the top (zero normal gradient of the velocity), walls in x and z (no-slip or
// free-slip, Setup::wall_x / wall_z).
//
// One step per advance(), a semi-implicit scheme (fluid/momentum.hpp, fluid/projection.hpp):
// convection (first-order upwind) and viscous stress explicit; the mass term, the exchange
// beta (u_s - u^{n+1}) and the pressure implicit; continuity at the new level with the
// porosity change (eps^{n+1} - eps^n) / dt of the last two exchanges (none on the first).
// Projection scheme: the implicit operator rho eps / dt + beta is diagonal on the faces, so
// eliminating the face velocities gives one exact pressure equation per step (a
// variable-coefficient Poisson / Darcy equation with coefficient eps^2 / (rho eps / dt +
// beta)); unlike a Chorin or incremental projection, that split with a mass-only
// coefficient, it has no splitting error, its steady state does not depend on dt, and in
// the bed (beta >> rho eps / dt) it reduces to the Darcy pressure equation that the
// physics there is.
//
// The explicit part is checked every step: a step whose max-norm growth factor exceeds 1
// (fluid/momentum.hpp) throws RunError with the numbers, as does a pressure solve that
// does not reach Setup::pressure_tolerance within Setup::max_iterations.
#include <Eigen/Core>

#include "fluid/mac_grid.hpp"
#include "fluid/model.hpp"
#include "fluid/momentum.hpp"
#include "fluid/projection.hpp"

namespace cgc::fluid {

/// The `mac` model (see above); built by make_model("mac", setup).
class Mac final : public Model {
 public:
  /// Checks `setup` (InputError naming the field) and starts from a gas at rest, P = 0.
  explicit Mac(const Setup& setup);

  /// One fluid step from t to t + dt [s] with the exchange of the new time level; the
  /// inflow is v0(t + dt). Throws RunError on a bad exchange, an unstable explicit part or
  /// a pressure solve that does not converge.
  StepReport advance(double t, double dt, const Exchange& exchange) override;
  /// Cell-centre fields after the last step (zero before the first).
  const Fields& fields() const override { return fields_; }

  /// State: steps, whether a previous porosity exists, the face velocities (x, y, z
  /// families), the pressure and the previous porosity.
  std::vector<double> checkpoint() const override;
  /// Restores a checkpoint() of a `mac` model on the same grid.
  void restore(const std::vector<double>& state) override;

  /// The staggered grid.
  const MacGrid& mac_grid() const { return mg_; }
  /// Interstitial velocity on the faces of each family [m/s], after the last step.
  const FaceArrays& face_velocity() const { return u_; }
  /// Porosity on the faces of each family (of the last exchange).
  const FaceArrays& face_porosity() const { return fx_.porosity; }
  /// Largest max-norm growth factor of the explicit terms in the last step (<= 1).
  double growth_factor() const { return growth_; }
  /// Number of completed steps.
  long steps() const { return steps_; }

 private:
  void update_fields();

  Setup setup_;
  MacGrid mg_;
  MomentumOptions options_;
  Projection projection_;
  FaceArrays u_, uhat_, a_;
  FaceExchange fx_;
  std::vector<double> eps_old_;  ///< porosity of the previous exchange
  bool have_old_ = false;
  Eigen::VectorXd p_;  ///< modified pressure at cell centres [Pa]
  Fields fields_;
  double growth_ = 0.0;
  long steps_ = 0;
};

/// Factory of the `mac` model for the registry.
std::unique_ptr<Model> make_mac(const Setup& setup);

}  // namespace cgc::fluid
