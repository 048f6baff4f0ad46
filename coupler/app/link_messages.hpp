#pragma once
// Part of the links (links.hpp): the translation between the scene and the run's plain
// structs on one side and the wire messages on the other, one function per message, so
// that each setting crosses the wire in one place. Tests call these directly.
#include <cstddef>
#include <string>

#include "app/scene.hpp"
#include "app/services.hpp"
#include "cgcosim.pb.h"
#include "core/ticks.hpp"

namespace cgc::coupler::messages {

/// The scene's DEM part: particles, contact law and its parameters, walls, the step asked for.
void dem_setup(const Scene& scene, cgcosim::wire::DemSetup* out);

/// The scene's fluid part on the DEM's time base, with the options of the chosen model only.
void fluid_setup(const Scene& scene, const TimeBase& time, cgcosim::wire::FluidSetup* out);

/// Decodes a State of `n` particles into `into` (radii only `with_radii`, spins only when
/// it carries them); throws RunError naming the field and `who` on a wrong size or a
/// non-finite value.
void take_state(const cgcosim::wire::State& state, std::size_t n, bool with_radii,
                const std::string& who, DemState& into);

/// Decodes Fields of `cells` cells into `into`, as take_state.
void take_fields(const cgcosim::wire::Fields& fields, std::size_t cells, const std::string& who,
                 GasState& into);

/// The DEM's chosen step, checked: a positive step whose whole number of ticks makes the
/// coupling interval `interval` [s] to 1e-9 (RunError naming `who` otherwise).
DemStep take_step(const cgcosim::wire::DemStep& step, double interval, const std::string& who);

}  // namespace cgc::coupler::messages
