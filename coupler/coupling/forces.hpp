#pragma once
// Grid to particles, and the momentum exchange handed to the gas (DESIGN.md "One coupling
// step", steps 2 and 4).
//
// The consistent exchange. Let W_ic be the trilinear weights of particle i on cell
// centres (interpolation.hpp; sum_c W_ic = 1). The particle sees the gas velocity
// u_i = sum_c W_ic u_c and gets the drag F_i = beta_i (u_i - v_i). The gas gets, per cell,
//   beta_c  = sum_i W_ic beta_i / V_cell                          [kg/(m^3 s)]
//   us_c    = sum_i W_ic beta_i v_i / sum_i W_ic beta_i           [m/s]
// (the beta-weighted solid velocity, not the volume-weighted one), and feels
// sum_c beta_c V_cell (us_c - u_c) = sum_i beta_i (v_i - u_i) = -sum_i F_i exactly: the
// distribution is the transpose of the interpolation. Interpolating with one operator and
// distributing with another (e.g. trilinear u_i but beta spread by the porosity weights),
// or pairing beta_c with the volume-weighted solid velocity, breaks this identity by
// sum_i beta_i (u_i - sum_c W'_ic u_c) or by the spread of beta_i / V_i within a cell.
// So: send Exchange::solid_velocity (beta-weighted) with Exchange::beta to the gas, and
// use the Mapper's volume-weighted solid velocity only for the solid-volume balance.
//
// Staggered use (exact over a coupling step): exchange() with the current gas velocity
// u^n, the gas advances with the exchange implicit to u^{n+1}, then forces() with u^{n+1}
// and DragUpdate::kFrozen: each particle gets beta_i (u_i^{n+1} - v_i) with the beta_i and
// v_i the gas was given, which is exactly what the implicit gas felt. The residual in
// Conservation then says so to round-off. (A DEM that re-evaluates beta_i (u_i - v) with
// its changing v during substeps departs from this by its own velocity change.)
//
// Coarse grain (coarse_grain.hpp): beta_i is the law at d_f times (d_c/d_f)^2 s, s = d_c/d_f.
// Pressure force F_p = -V_p (grad p + rho_g g) with V_p the simulated particle's volume;
// grad p is the gradient the gas returns (of the modified pressure p - rho_g g.x when
// `gravity` is set, which adds the hydrostatic buoyancy back; give gravity = 0 when the
// gradient is of the full pressure).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/bytes.hpp"
#include "core/grid.hpp"
#include "core/vec3.hpp"
#include "coupling/chunked_sum.hpp"
#include "coupling/drag.hpp"
#include "coupling/interpolation.hpp"
#include "coupling/mapping.hpp"
#include "coupling/particles.hpp"

namespace cgc::coupling {

/// Cell-centred gas fields as the fluid returns them.
struct GasFields {
  std::span<const Vec3> velocity;           ///< interstitial gas velocity per cell [m/s]
  std::span<const Vec3> pressure_gradient;  ///< pressure gradient per cell [Pa/m]
};

/// Per-cell exchange for the gas, plus the per-particle quantities it was built from.
struct Exchange {
  std::vector<double> beta;                  ///< momentum-exchange coefficient per cell [kg/(m^3 s)]
  std::vector<Vec3> solid_velocity;          ///< beta-weighted solid velocity per cell; 0 where beta = 0 [m/s]
  std::vector<double> particle_beta;         ///< beta_i [kg/s]
  std::vector<double> particle_porosity;     ///< eps at the particle centre [-]
  std::vector<Vec3> particle_gas_velocity;   ///< u_i the beta_i were evaluated with [m/s]
};

/// Per-particle fluid forces, and the linearised drag for DEM substeps:
/// F(v) = beta[i] (gas_velocity[i] - v) + pressure[i].
struct ParticleForces {
  std::vector<Vec3> drag;          ///< F_d = beta_i (u_i - v_i) [N]
  std::vector<Vec3> pressure;      ///< F_p = -V_p (grad p + rho_g g) [N]
  std::vector<Vec3> total;         ///< F_d + F_p [N] (the Forces message)
  std::vector<double> beta;        ///< beta_i used for F_d [kg/s]
  std::vector<Vec3> gas_velocity;  ///< u_i interpolated at the centre [m/s]
};

/// Conservation check of the last forces() call against the last exchange().
struct Conservation {
  Vec3 particle_drag;   ///< sum_i F_d,i [N]
  Vec3 gas_exchange;    ///< force on the gas, sum_c beta_c V_cell (us_c - u_c) [N]
  /// |particle_drag + gas_exchange| / sum_i beta_i (|u_i| + |v_i|) [-]: round-off when the
  /// drag uses the exchange's beta_i and the gas velocity the gas felt (kFrozen).
  double momentum_residual = 0.0;
  /// CellFields::volume_residual of the mapping passed to exchange() [-].
  double volume_residual = 0.0;
};

/// How forces() obtains beta_i.
enum class DragUpdate {
  kFrozen,      ///< beta_i of the last exchange() (consistent with what the gas felt)
  kReevaluate,  ///< beta_i from the law at the new slip (porosity of the last exchange())
};

/// Drag, pressure force and exchange for one grid and one drag law.
class ForceModel {
 public:
  /// `gravity` [m/s^2]: see the header comment (hydrostatic buoyancy).
  ForceModel(const Grid& grid, const DragLaw& law, const GasProps& gas, const Vec3& gravity = {});

  /// Step 2: beta_i at the slip against `gas_velocity` (cells x 1) and the porosity of
  /// `cells` interpolated at each centre; the per-cell exchange for the gas.
  const Exchange& exchange(const ParticleSet& particles, const CellFields& cells,
                           std::span<const Vec3> gas_velocity);

  /// Step 4: per-particle drag and pressure force from `gas`, with the particles of the
  /// last exchange() (same count and order). Also fills conservation().
  const ParticleForces& forces(const ParticleSet& particles, const GasFields& gas,
                               DragUpdate update = DragUpdate::kFrozen);

  /// While the gas is held steady: the beta_i and forces of the particles `changed` only
  /// (indices; their positions or speeds changed) against `cells` and `gas`, as exchange()
  /// and a frozen forces() would give them; every other particle keeps those of the last
  /// call. The cell exchange is left as it was (the gas does not step).
  const ParticleForces& refresh(const ParticleSet& particles, std::span<const std::uint32_t> changed,
                                const CellFields& cells, const GasFields& gas);
  /// Both steps on one gas field (exchange, then frozen forces).
  const ParticleForces& compute(const ParticleSet& particles, const CellFields& cells,
                                const GasFields& gas) {
    exchange(particles, cells, gas.velocity);
    return forces(particles, gas, DragUpdate::kFrozen);
  }

  /// The last exchange.
  const Exchange& last_exchange() const { return exchange_; }
  /// The last forces.
  const ParticleForces& last_forces() const { return forces_; }
  /// Conservation of the last forces() call.
  const Conservation& conservation() const { return conservation_; }

  /// Checkpoints: the last exchange and forces, which refresh() and last_forces() continue.
  void save(ByteWriter& out) const;
  /// Throws RunError on an image of another grid.
  void load(ByteReader& in);

 private:
  void resize(std::size_t n);
  /// The checkpoint's layout, for both directions (core/bytes.hpp).
  template <typename IO, typename F>
  static void image(IO& io, F& f);
  /// Particle q against the cell porosity and gas velocity, as exchange() takes it: its
  /// stencil and beta (stored in exchange_'s per-particle arrays); `bad` when out of range.
  struct ParticleGas {
    Stencil stencil;
    double beta;
    bool bad;
  };
  ParticleGas particle_gas(const ParticleSet& particles, std::size_t q, const double* eps_cell, const Vec3* u_cell);
  /// Throws the RunError for particle q's beta or porosity (after particle_gas()).
  [[noreturn]] void bad_beta(std::size_t q) const;
  /// Particle q's drag beta (u - v) and pressure force at gas velocity u and pressure
  /// gradient gp, into forces_; returns the drag.
  Vec3 store_force(const ParticleSet& particles, std::size_t q, double beta, const Vec3& u, const Vec3& gp);
  /// A removed particle (ParticleSet::gone): no exchange, no force.
  void clear(std::size_t q);

  Grid grid_;
  Interpolator interp_;
  DragLaw law_;
  GasProps gas_;
  Vec3 gravity_;
  Vec3 hydrostatic_;  ///< rho_g g [N/m^3]
  ChunkedSum sum_;
  std::vector<double> packed_;
  std::vector<double> chunk_drag_;  ///< chunks x 4: sum F_d (x, y, z), scale
  double volume_residual_ = 0.0;
  Exchange exchange_;
  ParticleForces forces_;
  Conservation conservation_;
};

}  // namespace cgc::coupling
