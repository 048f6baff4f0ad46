#pragma once
// The steady-gas hold (scene run.skip.steady_gas): while the bed hardly moves and the gas
// has stopped changing, the fluid is not stepped; it keeps its fields (Advance.hold) and the
// coupler recomputes the forces of the few particles that moved only. A fixed bed asleep
// then costs no pressure solve per coupling step.
//
// A step may be held when every one of these holds:
//   - the last solved fluid step changed the gas the particles feel by less than
//     `tolerance` (GasHoldState::change): at every particle's centre, the change of the gas
//     velocity interpolated there (the stencil the drag uses) over the largest interpolated
//     gas speed, and the same for the pressure gradient. The change is taken at the
//     particles' present positions, so a particle's own motion does not count; cells no
//     particle's stencil reaches (the freeboard, whose flow may develop for minutes by
//     viscous diffusion across the box) do not count either;
//   - the DEM's answer was partial (few particles moved), and the porosity differs from
//     the one that step was solved with by less than `tolerance` in every cell;
//   - the inflow is the same at the start of the solved step and at the end of this one,
//     with no point of gas.inflow_schedule between them at another velocity;
//   - the hold has lasted less than `max_hold` of simulated time (then one step is solved,
//     and the hold goes on if the gas still has not changed).
// A held gas is a steady solution to within `tolerance` per step, so the forces it gives
// differ from the solved ones by at most that, times the steps of one hold.
#include <utility>
#include <vector>

#include "app/state.hpp"
#include "core/grid.hpp"
#include "core/ticks.hpp"

namespace cgc::coupler {

struct GasHoldRule {
  bool enabled = false;
  double tolerance = 1e-5;  ///< relative change per step [-] (run.skip.gas_tolerance)
  Tick max_hold = 0;        ///< longest hold [ticks] (run.skip.gas_max_hold)
  double tick_seconds = 0.0;
  Grid grid;  ///< the gas grid
  /// gas.inflow_schedule (time [s], superficial velocity [m/s]); empty: a constant inflow.
  std::vector<std::pair<double, double>> inflow_schedule;
  /// run.skip.quiet_steps: a step in which nothing can change (every particle asleep, the
  /// gas held and holding) exchanges no message (scheme.hpp, CouplingScheme::catch_up).
  bool quiet_steps = false;
};

/// Whether the step from state.tick to `next` may hold the gas (after the porosity of the
/// step's start has been mapped).
bool may_hold(const GasHoldRule& rule, const CouplerState& state, Tick next);

/// Records a hold of the step from state.tick (counted in state.skipped).
void note_held(CouplerState& state);

/// Before a solved step from state.tick: keeps the gas and porosity it starts from.
void note_solving(const GasHoldRule& rule, CouplerState& state);

/// After a solved step: the change it made (GasHoldState::change), looked at only when the
/// DEM's last answer was partial (1 otherwise: no hold after a whole answer).
void note_solved(const GasHoldRule& rule, CouplerState& state);

}  // namespace cgc::coupler
