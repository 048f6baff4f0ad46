#pragma once
// Stability guards with numbers (docs/STABILITY.md "Guards"): the criteria that decide
// whether a CFD-DEM run is stable and resolved, each with its value, the value above which
// a run warns and the one above which it is refused, and the scene key that moves it.
// `coupler --check` prints them from the scene alone (the DEM's step from the contact
// law's closed forms); the start of a run prints them again from the DEM's own answer and
// refuses (InputError, exit 2) a scene beyond a hard limit. During the run RunWatch checks
// every answer and stops the run (RunError, exit 1) naming the quantity, the step, the
// particle or cell and the value; IntervalControl halves and restores an automatic
// coupling interval (coupling.interval: auto) from the same quantities.
//
// Plain arithmetic on the scene and the state: no sockets, no files.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "app/scene.hpp"
#include "app/services.hpp"
#include "app/state.hpp"
#include "core/error.hpp"
#include "core/grid.hpp"
#include "core/ticks.hpp"

namespace cgc::coupler {

/// Halvings of an automatic coupling interval: the shortest is max_interval / 2^this, and
/// the DEM's steps per max_interval are a multiple of 2^this (DemSetup.steps_multiple).
constexpr int kIntervalLevels = 4;

/// The start-up forecast of the deepest contact, "peak overlap / diameter" (assess): a
/// single head-on wall impact at the fastest speed to expect. It warns at 5% of the
/// diameter and refuses at a quarter; it is not RunWatch's measured limit (5%), since the
/// speed it assumes (a fall through the whole box at the terminal velocity) is conservative
/// and a 5% refusal would turn away ordinary beds.
constexpr double kImpactOverlapWarn = 0.05;
constexpr double kImpactOverlapLimit = 0.25;

/// The share of the gas cells the porosity floor may act on (the stability classifier's
/// silent level): above it the gas flows through a porosity the particles do not have.
/// Refused above it in the first mapping (assess), stopped above it as the mean over the
/// last kFloorWindow coupling steps (RunWatch).
constexpr double kFloorShareLimit = 0.01;
constexpr std::size_t kFloorWindow = 10;

/// One criterion. `value` above `warn` warns; above `limit` (when limit > 0) the run is
/// refused at its start.
struct Criterion {
  std::string quantity;   ///< what it measures, e.g. "gas CFL above the bed"
  double value = 0.0;
  double warn = 0.0;
  double limit = 0.0;     ///< 0: none (a warning only)
  std::string key;        ///< the scene key that moves it
  std::string pass;       ///< a setting of `key` at which it passes its warning level
  std::string basis;      ///< how `value` is computed
  bool interval_bound = false;  ///< grows with the coupling interval (automatic intervals obey it)

  bool warns() const { return value > warn; }
  bool refused() const { return limit > 0.0 && value > limit; }
  /// "name = value (warn above w, limit l): basis" and, when it warns, what passes.
  std::string line() const;
  /// The InputError of a refused criterion (named by `key`).
  InputError refusal() const;
};

/// What the criteria need besides the scene: the DEM's step and the bed.
struct GuardInputs {
  double dt = 0.0;            ///< the DEM step [s]
  double contact_time = 0.0;  ///< t_c of the lightest pair [s]
  double stable_step = 0.0;   ///< the DEM's bound [s]
  std::string step_source;    ///< "the DEM" or how it was estimated
  double interval = 0.0;      ///< the coupling interval the run starts with [s]
  double packing = 0.0;       ///< bulk solid fraction of the bed [-]
  double max_speed = 0.0;     ///< fastest particle at the start [m/s]
  double floor_hits = -1.0;   ///< cells the porosity floor acted on in the first mapping; < 0: not mapped yet
  double floor_lowest = 1.0;  ///< the first mapping's lowest porosity before the floor [-]
  /// The largest coupling.porosity_floor that would act on at most kFloorShareLimit of the
  /// cells of the first mapping (coupling::Mapper::floor_passing) [-].
  double floor_passing = 1.0;
};

/// The inputs from the scene alone (for --check): the bed from its particles, the DEM's
/// step from the closed forms of the linear spring-dashpot law (core/spring_dashpot.hpp)
/// as the native DEM chooses it (the fraction of t_c, before the DEM fits it to a whole
/// number of steps); `step_source` says so. Another law: contact_time 0, the DEM criteria
/// are then left to the start of the run.
GuardInputs estimate_inputs(const Scene& scene);

/// The inputs at the start of a run: `step` as the DEM chose it, the bed as it reported it.
GuardInputs run_inputs(const Scene& scene, const DemStep& step, const DemState& particles, double interval);

/// Every criterion that applies to `scene` (the gas ones only with a fluid).
std::vector<Criterion> assess(const Scene& scene, const GuardInputs& in);

/// Logs every criterion, warns about those beyond their warning level, and throws
/// InputError naming the key of the first one beyond its hard limit.
void enforce(const std::vector<Criterion>& criteria);

/// The level (interval = max_interval / 2^level) an automatic coupling interval starts
/// at: the lowest at which no interval-bound criterion warns, else kIntervalLevels.
int start_level(const Scene& scene, GuardInputs in);

/// What RunWatch measured on the last step.
struct Watched {
  double gas_cfl = 0.0;        ///< interval x max over cells of sum_e |u_e| / h_e [-]
  std::size_t gas_cell = 0;    ///< where (flat index)
  std::array<int, 3> gas_ijk{0, 0, 0};  ///< ... its (i, j, k)
  double travel = 0.0;         ///< interval x max particle speed / smallest cell size [-]
  std::size_t particle = 0;    ///< which
};

/// The checks of every coupling step: throws RunError, naming the quantity, the coupling
/// step and time, the particle or cell and the value, for a non-finite particle or gas
/// value, a particle through a wall, an overlap above kOverlapLimit, or the porosity floor
/// acting on more than kFloorShareLimit of the gas cells over the last kFloorWindow steps.
class RunWatch {
 public:
  explicit RunWatch(const Scene& scene);
  /// Checks `state` after the step that ended at `time` [s] (coupling step `step`), whose
  /// interval was `interval` [s]; returns the measured CFL and travel. Adds the step's
  /// share of floored cells to state.floor.shares (the window is checkpointed with the
  /// state, so a resumed run stops where the whole one does).
  Watched check(CouplerState& state, std::size_t step, double time, double interval);

  /// Of the diameter, the DEM's largest overlap at the end of a coupling step: the warning
  /// (a small-overlap law strained), and the stop at the classifier's silent level (5%;
  /// the plug crushed against the lid at 3 m/s reached 6.3%, docs/STABILITY.md).
  static constexpr double kOverlapWarn = 0.02;
  static constexpr double kOverlapLimit = 0.05;

 private:
  const Scene& scene_;
  Grid grid_;
  double h_min_ = 0.0;
  bool warned_overlap_ = false, warned_cfl_ = false;
};

/// The automatic coupling interval's level over the run (state.interval): halved when the
/// measured gas CFL or particle travel passes kHigh, restored one level at a time (no
/// further than the start level) after kCalmSteps steps below kLow, on a tick where the
/// longer interval fits. Deterministic: it reads only the state.
struct IntervalControl {
  static constexpr double kHigh = 0.5, kLow = 0.2;
  static constexpr int kCalmSteps = 10;
  /// The level of the next step, from the measurements of the last one (`ticks_max`: the
  /// ticks of max_interval); logs each change with the quantity that caused it.
  static void update(IntervalState& s, const Watched& w, Tick tick, Tick ticks_max, double dt);
};

}  // namespace cgc::coupler
