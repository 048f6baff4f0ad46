#pragma once
// Everything a later coupling step or the run's output depends on, in one plain struct:
// a checkpoint of the coupler is this struct (with the services' own state). The parts of
// the coupler (scheme, coupling, recorder) read and update it; none keeps run state of its
// own beyond caches rebuilt from it.
#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "app/services.hpp"
#include "core/ticks.hpp"

namespace cgc::coupler {

/// Per coupling step of a fluid run, for the summary's second-half statistics.
struct BedSeries {
  std::vector<double> time;               ///< [s]
  std::vector<double> pressure_gradient;  ///< between the probes [Pa/m]
  std::vector<double> pressure_drop;      ///< over the gas domain, base to top [Pa]
  std::vector<double> porosity;           ///< of the slab between the probes [-]
  std::vector<double> rms_speed;          ///< [m/s]
  std::vector<double> bed_height;         ///< [m]

  /// The names run.stop_when may watch, the order of named().
  static std::vector<std::string> names() {
    return {"bed_pressure_gradient", "bed_porosity", "bed_height", "rms_speed"};
  }
  /// The series called `name`, one of names() (the scene reader admits no other).
  const std::vector<double>& named(const std::string& name) const {
    if (name == "bed_porosity") return porosity;
    if (name == "bed_height") return bed_height;
    if (name == "rms_speed") return rms_speed;
    return pressure_gradient;
  }
};

/// Why the run ended (summary.json "stop").
struct StopState {
  std::string reason = "duration";  ///< duration | steady | precision | settled
  bool precision_reached = false;   ///< every run.stop_when series known to its tolerance
};

/// Running statistics of the coupling itself (summary.json "coupling", "pressure_solve").
struct CouplingStats {
  double worst_momentum_residual = 0.0;  ///< of the steps where the exchange is exact [-]
  double worst_volume_residual = 0.0;    ///< of the solid volume in the mapping [-]
  double min_porosity = 1.0;             ///< smallest mapped porosity before the floor [-]
  long long iterations_sum = 0;          ///< pressure-solver iterations, summed over steps
  int iterations_max = 0;
  double residual_max = 0.0;  ///< largest final pressure-solve residual [-]
};

/// Where the coupler's own time went [s] (the services report theirs in their answers).
struct CouplerCosts {
  double mapping = 0.0;  ///< particles to cells: porosity and the exchange for the gas
  double forces = 0.0;   ///< cells to particles: interpolation and drag
  double output = 0.0;   ///< series, frames
};

/// What the coupler skipped (summary.json "skipped"; the DEM's own counts are in
/// DemState::sleep).
struct SkipCounts {
  std::size_t unchanged_states = 0;        ///< DEM answers in which nothing moved
  std::size_t partial_states = 0;          ///< DEM answers with only the particles that moved
  std::size_t particles_not_sent = 0;      ///< over the partial answers
  std::size_t mappings = 0;                ///< porosity mappings not redone (nothing moved)
  std::size_t partial_mappings = 0;        ///< mappings of only the particles that moved
  std::size_t particles_not_remapped = 0;  ///< over the partial mappings
  std::size_t fluid_steps_held = 0;  ///< fluid steps (pressure solves) skipped: the gas held steady
  std::size_t forces_kept = 0;       ///< particle forces kept while the gas was held
};

/// What the steady-gas hold (run.skip.steady_gas; app/gas_hold.hpp) knows of the gas.
struct GasHoldState {
  /// Relative change of the gas over the last fluid step that was solved (gas_hold.hpp).
  double change = 1.0;
  std::vector<Vec3> velocity_before, gradient_before;  ///< the gas before that step
  std::vector<double> porosity_solved;                 ///< the porosity that step was solved with
  Tick solved_at = 0;                                  ///< its start tick
  Tick held_since = -1;                                ///< start of the present hold; -1: none
};

/// An automatic coupling interval (coupling.interval: auto; guards.hpp IntervalControl):
/// the interval is max_interval / 2^level.
struct IntervalState {
  int level = 0;         ///< of the next step
  int start_level = 0;   ///< chosen at the start; never exceeded
  int calm_steps = 0;    ///< consecutive steps below IntervalControl::kLow
  std::size_t halvings = 0, restores = 0;  ///< changes over the run

  /// Ticks of one coupling step at `level` (of the next step by default), given those of
  /// the longest interval.
  static Tick ticks(Tick ticks_max, int level) { return ticks_max >> level; }
  Tick ticks(Tick ticks_max) const { return ticks(ticks_max, this->level); }
};

/// The porosity floor (coupling.porosity_floor) in the mappings: the last one's figures,
/// and the window RunWatch stops on (guards.hpp).
struct FloorState {
  std::size_t hits = 0;         ///< cells the floor acted on in the last mapping
  std::size_t lowest_cell = 0;  ///< that mapping's cell of the lowest porosity before the floor
  double lowest = 1.0;          ///< that porosity [-]
  /// The share of the cells floored in the mapping of each of the last coupling steps,
  /// oldest first (at most kFloorWindow, guards.hpp).
  std::vector<double> shares;
};

struct CouplerState {
  Tick tick = 0;  ///< simulated time, in ticks of the DEM step
  std::size_t coupling_steps = 0;
  DemState particles;                 ///< as last reported by the DEM
  GasState gas;                       ///< as last reported by the fluid (zero fields without one)
  std::vector<double> porosity;       ///< last mapped porosity per cell [-]
  std::vector<double> fine_diameter;  ///< d_f by particle [m]
  std::vector<double> density;        ///< by particle [kg/m^3]
  std::vector<double> volume;         ///< simulated volume by particle [m^3]; 0 once removed
  double total_mass = 0.0;            ///< at the start [kg]
  /// After a DEM answer: the particles it removed take no more volume.
  void take_removals() {
    for (std::uint32_t i : particles.newly_removed) volume[i] = 0.0;
  }
  double initial_bed_height = 0.0;    ///< [m]
  BedSeries series;
  StopState stop;
  CouplingStats stats;
  CouplerCosts costs;
  SkipCounts skipped;
  /// Quiet steps (run.skip.quiet_steps): the services are at tick `behind_from` while the
  /// coupler has taken quiet steps on to `tick` (-1: they are at `tick`). Never behind at a
  /// checkpoint (caught up first), so not in its image; `quiet_steps` counts them over the
  /// run (the checkpoint's text "quiet_steps").
  Tick behind_from = -1;
  double behind_since = 0.0;  ///< when they fell behind [s, a monotonic clock]
  std::size_t quiet_steps = 0;
  GasHoldState hold;
  IntervalState interval;
  FloorState floor;
};

/// The spacing of the bed series' samples for their statistics [s]: the coupling interval,
/// or with an automatic one (`adaptive`) its mean over the run so far.
inline double sample_spacing(const CouplerState& s, const TimeBase& time, bool adaptive) {
  if (!adaptive || s.coupling_steps == 0) return time.coupling_interval();
  return time.seconds(s.tick) / static_cast<double>(s.coupling_steps);
}

}  // namespace cgc::coupler
