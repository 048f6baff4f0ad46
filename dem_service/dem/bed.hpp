#pragma once
// Bed filling and the settled-bed summary (PAPER.md §4): particles created on a lattice
// (core/lattice.hpp) fall under gravity until the kinetic energy drops below a
// threshold; then the bed's height, bulk packing fraction and contacts are measured.
//
// Bed height: the mean over x-z columns (one largest diameter wide) of the highest
// particle top y + r whose centre lies in the column, empty columns skipped. This is the
// free surface a ruler would read, which is what the paper's bulk packing ("number of
// particles times particle volume over the total volume enclosing them") is taken over.
// A quantile of the particle volume (say 99 %) would sit inside the top layer, a
// fraction of a diameter low, by an amount that depends on the bed height; the maximum
// over all particles would follow the one highest grain. A column one diameter wide
// holds about one top-layer grain, so its highest top is the local surface; a lone
// grain above the bed moves the mean by (its height above the bed) / (columns), e.g.
// 0.1 m / 256 = 0.4 mm for the 6 mm bed.
#include <cstddef>
#include <vector>

#include "core/ticks.hpp"
#include "core/vec3.hpp"
#include "dem/solver.hpp"

namespace cgc::dem {

/// When a falling bed counts as settled.
struct SettleCriteria {
  /// Settled when the mass-weighted rms speed (translation only: core/motion.hpp says why)
  /// drops below this [m/s].
  double rms_speed = 1.0e-3;
  Tick check_interval = 200;  ///< steps between checks
  Tick max_steps = 10'000'000;  ///< give up after this many steps
};

/// What settle() did.
struct SettleResult {
  bool settled = false;   ///< the criterion was met within max_steps
  Tick steps = 0;         ///< steps advanced
  double rms_speed = 0.0; ///< at the end [m/s]
};

/// Advances `solver` until the criterion holds (checked every check_interval steps).
SettleResult settle(Solver& solver, const SettleCriteria& criteria);

/// The summary of a settled bed.
struct BedSummary {
  std::size_t particles = 0;     ///< number of particles
  double particle_volume = 0.0;  ///< total particle volume [m^3]
  double floor = 0.0;            ///< y of the box floor (walls.lo.y) [m]
  double bed_height = 0.0;       ///< free surface above the floor (see above) [m]
  /// Bulk packing fraction: particle volume / (box x-z cross-section x bed height) [-].
  double bulk_packing = 0.0;
  double mean_contacts = 0.0;    ///< particle-particle contacts per particle [-]
  double max_overlap_ratio = 0.0;  ///< largest overlap / diameter (Diagnostics) [-]
};

/// Measures the bed in `solver`'s box (the particles present: those removed left it).
BedSummary measure_bed(const Solver& solver);
/// The same from diagnostics already taken of `solver` (saves computing them twice).
BedSummary measure_bed(const Solver& solver, const Diagnostics& diagnostics);
/// The same for particles of radii `r` [m] in the box `box`, from their `diagnostics`
/// (another engine's particles: dem_service/lammps).
BedSummary measure_bed(const std::vector<double>& r, const Walls& box, const Diagnostics& diagnostics);

/// The free-surface height [m, absolute y] of particles (centres `x`, radii `r`) in the
/// x-z extent of `box` (see the file comment); `column` [m] is the column width. 0 when
/// there are no particles.
double surface_height(const std::vector<Vec3>& x, const std::vector<double>& r,
                      const Walls& box, double column);

}  // namespace cgc::dem
