#pragma once
// Simulated time is kept in integer ticks of the DEM step, so that nothing drifts:
// t = tick * dt_dem exactly as the product of two numbers, never as a running sum.
#include <cstdint>
#include <string>

namespace cgc {

using Tick = std::int64_t;

/// The time base of a run: the DEM step and the coupling interval in ticks.
struct TimeBase {
  double dt = 0.0;                ///< seconds per tick (the DEM step)
  Tick ticks_per_coupling = 1;    ///< DEM steps per coupling interval (= one fluid step)

  double seconds(Tick t) const { return static_cast<double>(t) * dt; }
  double coupling_interval() const { return seconds(ticks_per_coupling); }
  /// Number of ticks in `seconds`, rounded to the nearest tick; throws RunError beyond
  /// 2^62 ticks (or for a non-finite number) rather than wrap.
  Tick ticks(double seconds) const;
};

/// The number of DEM steps in one coupling interval `dt_couple`; throws InputError naming
/// `field` (with both numbers) unless `dt_couple` is a whole multiple of `dt_dem` within
/// 1e-9 relative.
Tick whole_steps(double dt_couple, double dt_dem, const std::string& field);

}  // namespace cgc
