#include "app/interphase.hpp"

#include <algorithm>
#include <chrono>

#include "core/bytes.hpp"
#include "coupling/drag.hpp"
#include "coupling/forces.hpp"
#include "coupling/mapping.hpp"

namespace cgc::coupler {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

coupling::ParticleSet particle_set(const CouplerState& s) {
  return {s.particles.position, s.particles.velocity, s.particles.radius, s.fine_diameter, s.particles.removed};
}

}  // namespace

Interphase::Interphase(const Scene& scene, const Grid& grid, double max_diameter)
    : linearised_(scene.coupling.linearised_drag) {
  scheme_ = scene.coupling.porosity_scheme == "auto"
                ? coupling::recommended_scheme(grid, max_diameter)
                : scene.coupling.porosity_scheme;
  mapper_ = std::make_unique<coupling::Mapper>(
      grid,
      coupling::MappingParams{scheme_, scene.coupling.smoothing_length,
                              scene.coupling.porosity_floor},
      max_diameter);
  const coupling::DragLaw drag =
      coupling::drag_laws().make(scene.coupling.drag_law, "coupling.drag_law");
  force_model_ = std::make_unique<coupling::ForceModel>(
      grid, drag, coupling::GasProps{scene.gas.density, scene.gas.viscosity}, scene.dem.gravity);
}

Interphase::~Interphase() = default;

void Interphase::map_porosity(CouplerState& state) {
  const auto t0 = Clock::now();
  const coupling::ParticleSet ps = particle_set(state);
  const DemState& p = state.particles;
  if (cells_ != nullptr && p.unchanged()) {
    ++state.skipped.mappings;
    reused_floor_hits_ += cells_->floor_hits;  // the floor still acts on the reused porosity
  } else {
    // Only the particles that moved; a particle removed is mapped out by a whole mapping
    // (which also recounts the particle volume the residual is measured against).
    if (cells_ != nullptr && p.partial && p.newly_removed.empty()) {
      cells_ = &mapper_->update(ps, p.changed, p.changed_from_position, p.changed_from_velocity);
      ++state.skipped.partial_mappings;
      state.skipped.particles_not_remapped += p.position.size() - p.changed.size();
    } else {
      cells_ = &mapper_->map(ps);
    }
    state.porosity = cells_->porosity;
    state.stats.worst_volume_residual =
        std::max(state.stats.worst_volume_residual, cells_->volume_residual);
    state.stats.min_porosity = std::min(state.stats.min_porosity, cells_->min_raw_porosity);
    state.floor.hits = cells_->floor_hits;
    state.floor.lowest = cells_->min_raw_porosity;
    state.floor.lowest_cell = cells_->min_raw_cell;
  }
  state.costs.mapping += since(t0);
}

ExchangeOut Interphase::exchange(CouplerState& state) {
  const auto t0 = Clock::now();
  // The gas treats the exchange implicitly over the next step, from its velocity now.
  const coupling::Exchange& x =
      force_model_->exchange(particle_set(state), *cells_, state.gas.velocity);
  state.costs.mapping += since(t0);
  return {state.porosity, x.solid_velocity /* beta-weighted (forces.hpp) */, x.beta};
}

ForcesOut Interphase::forces(CouplerState& state, bool exact) {
  const auto t0 = Clock::now();
  // With the beta_i of the last exchange and the current gas velocity: in the serial scheme
  // the gas has just advanced with that exchange, so the particles get exactly minus what
  // the gas got.
  const coupling::ParticleForces& pf =
      force_model_->forces(particle_set(state), {state.gas.velocity, state.gas.pressure_gradient},
                           coupling::DragUpdate::kFrozen);
  if (exact && !linearised_)
    state.stats.worst_momentum_residual = std::max(state.stats.worst_momentum_residual,
                                                   force_model_->conservation().momentum_residual);
  state.costs.forces += since(t0);
  if (linearised_) return {pf.pressure, pf.beta, pf.gas_velocity, false, {}};
  return {pf.total, {}, {}, false, {}};
}

ForcesOut Interphase::held_forces(CouplerState& state) {
  const auto t0 = Clock::now();
  const coupling::ParticleForces& pf =
      force_model_->refresh(particle_set(state), state.particles.changed, *cells_,
                            {state.gas.velocity, state.gas.pressure_gradient});
  const std::vector<std::uint32_t>& changed = state.particles.changed;
  state.skipped.forces_kept += state.particles.position.size() - changed.size();
  held_force_.resize(changed.size());
  held_beta_.resize(linearised_ ? changed.size() : 0);
  held_gas_velocity_.resize(linearised_ ? changed.size() : 0);
  for (std::size_t k = 0; k < changed.size(); ++k) {
    const std::uint32_t i = changed[k];
    held_force_[k] = linearised_ ? pf.pressure[i] : pf.total[i];
    if (linearised_) {
      held_beta_[k] = pf.beta[i];
      held_gas_velocity_[k] = pf.gas_velocity[i];
    }
  }
  state.costs.forces += since(t0);
  return {held_force_, held_beta_, held_gas_velocity_, true, changed};
}

std::span<const Vec3> Interphase::last_force() const {
  return force_model_->last_forces().total;
}

std::string Interphase::save() const {
  ByteWriter out;
  out.put(cells_ != nullptr);
  out.put(reused_floor_hits_);
  mapper_->save(out);
  force_model_->save(out);
  return out.take();
}

void Interphase::restore(std::string_view image) {
  ByteReader in(image, "the coupler's mapping checkpoint");
  const bool mapped = in.get<bool>();
  in.get(reused_floor_hits_);
  mapper_->load(in);
  force_model_->load(in);
  in.finish();
  cells_ = mapped ? &mapper_->last() : nullptr;
}

double Interphase::floor_passing(double share) const { return mapper_->floor_passing(share); }

std::size_t Interphase::floor_hits() const {
  return mapper_->floor_hits_total() + reused_floor_hits_;
}

}  // namespace cgc::coupler
