#pragma once
// The coupler's share of a coupling step (DESIGN.md "One coupling step", steps 2 and 4):
// particles to cells (porosity, and the exchange the gas treats implicitly) and cells to
// particles (drag and pressure force), on the state of the run, with the accounting the
// summary reports. The physics is coupler_core's; this part owns the mapper and force
// model built for the scene.
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "app/scene.hpp"
#include "app/services.hpp"
#include "app/state.hpp"
#include "core/grid.hpp"

namespace cgc::coupling {
class Mapper;
struct CellFields;
class ForceModel;
}  // namespace cgc::coupling

namespace cgc::coupler {

class Interphase {
 public:
  /// Builds the mapping and force model of `scene` on `grid`; `max_diameter` [m] (the
  /// largest simulated diameter) picks the `auto` porosity scheme and the default
  /// smoothing length. Throws InputError naming the scene key of a bad setting.
  Interphase(const Scene& scene, const Grid& grid, double max_diameter);
  ~Interphase();

  /// Step 2: the porosity of the particles of `state` (into state.porosity) and the
  /// exchange for the gas from its current velocity. The views stay valid until the next call.
  /// Particles the DEM reports unchanged are not mapped again (the last mapping is theirs;
  /// counted in state.skipped.mappings); the exchange is always recomputed from the gas.
  ExchangeOut map(CouplerState& state) {
    map_porosity(state);
    return exchange(state);
  }
  /// The two halves of map(): the porosity (into state.porosity) ...
  void map_porosity(CouplerState& state);
  /// ... and the exchange from it and the gas.
  ExchangeOut exchange(CouplerState& state);

  /// Step 4: the fluid forces on the particles from state.gas, with the beta_i of the last
  /// map(). `exact`: the gas has felt exactly these forces (the serial scheme), so their
  /// momentum residual enters the statistics (unless the DEM re-evaluates the drag).
  ForcesOut forces(CouplerState& state, bool exact);

  /// Step 4 while the gas is held steady (state.gas unchanged since the last forces()):
  /// only the particles that moved (state.particles.changed) get new forces, and only
  /// theirs are returned (a partial ForcesOut); after map_porosity() of a partial answer.
  ForcesOut held_forces(CouplerState& state);

  /// The total fluid force on each particle of the last forces() call (empty before) [N].
  std::span<const Vec3> last_force() const;
  /// The porosity scheme in use (`auto` resolved).
  const std::string& porosity_scheme() const { return scheme_; }
  /// Cells where the porosity floor acted, over the run.
  std::size_t floor_hits() const;
  /// The largest coupling.porosity_floor that would have acted on at most `share` of the
  /// cells of the last mapping (coupling::Mapper::floor_passing).
  double floor_passing(double share) const;

  /// Checkpoints: the last mapping and forces, which the next step continues (a partial
  /// re-mapping, the forces kept while the gas is held).
  std::string save() const;
  /// Restores save()'s image into an Interphase built from the same scene and grid.
  void restore(std::string_view image);

 private:
  bool linearised_ = false;
  std::string scheme_;
  std::unique_ptr<coupling::Mapper> mapper_;
  const coupling::CellFields* cells_ = nullptr;  ///< the last mapping (the Mapper's)
  std::size_t reused_floor_hits_ = 0;            ///< floor hits of the mappings reused
  std::vector<Vec3> held_force_,
      held_gas_velocity_;  ///< held_forces()' arrays, by changed particle
  std::vector<double> held_beta_;
  std::unique_ptr<coupling::ForceModel> force_model_;
};

}  // namespace cgc::coupler
