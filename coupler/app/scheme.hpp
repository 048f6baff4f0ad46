#pragma once
// Coupling schemes: how one coupling step orders the services' work (DESIGN.md "One
// coupling step", docs/PROTOCOL.md). A scheme is chosen by name through a registry, like
// every other model, and is written against the service interfaces of services.hpp, so
// tests drive it with in-process fakes. It keeps no state of its own: everything a later
// step needs is in CouplerState.
//
// A scheme's step(next) advances every service from state.tick to `next` and leaves their
// answers in `state` (particles, gas, porosity); the caller then moves state.tick on.
#include <memory>

#include "app/gas_hold.hpp"
#include "app/interphase.hpp"
#include "app/services.hpp"
#include "app/state.hpp"
#include "core/registry.hpp"

namespace cgc::coupler {

/// What a scheme drives: the DEM always; the fluid and the interphase coupling only in a
/// run with gas (both null otherwise).
struct SchemeParts {
  DemPeer& dem;
  FluidPeer* fluid = nullptr;
  Interphase* interphase = nullptr;
  GasHoldRule hold;  ///< when the gas may be held steady (disabled by default)
};

class CouplingScheme {
 public:
  virtual ~CouplingScheme() = default;
  /// One coupling step from state.tick to `next`; `with_angular_velocity` asks the DEM for
  /// the spins in its answer.
  virtual void step(Tick next, bool with_angular_velocity, CouplerState& state) = 0;
  /// Brings the services to state.tick when quiet steps (run.skip.quiet_steps) left them
  /// behind: one Advance (the fluid's a hold) over those steps, and their answers. A step
  /// catches up by itself when it needs them; the run calls this before a checkpoint and at
  /// its end.
  virtual void catch_up(bool /*with_angular_velocity*/, CouplerState& /*state*/) {}
};

using SchemeFactory = std::unique_ptr<CouplingScheme> (*)(const SchemeParts&);

/// The schemes by name: `serial` (the gas first, then the particles under the new gas),
/// `parallel` (both at once, the particles under the gas of the step's start) and
/// `dem_only` (no gas: the DEM alone, the run a scene without a fluid model gets).
const Registry<SchemeFactory>& coupling_schemes();

/// Builds the scheme called `name` (`field` names the scene key that chose it). Throws
/// InputError when the scheme needs a fluid that `parts` lacks.
std::unique_ptr<CouplingScheme> make_scheme(const std::string& name, const SchemeParts& parts,
                                            const std::string& field = "coupling.scheme");

}  // namespace cgc::coupler
