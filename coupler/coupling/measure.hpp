#pragma once
// What the coupler measures on a run (README "Output", summary.json): the bed pressure
// gradient between two probe planes, the pressure drop over the whole gas domain, the
// porosity of the slab between the probes, the rms particle speed, and the statistics of
// a series over the second half of a run. Pure functions on plain arrays.
#include <span>
#include <vector>

#include "core/grid.hpp"
#include "core/vec3.hpp"

namespace cgc::coupling {

/// Mean of the cell-centred `pressure` [Pa] over the horizontal plane at height `y` [m]:
/// linear between the two layers of cell centres around it, the first or last layer
/// below or above the outermost centres.
double plane_pressure(const Grid& grid, std::span<const double> pressure, double y);

/// The bed pressure gradient between the planes at `y_low` < `y_high` [Pa/m], positive
/// when the pressure falls upwards (as the Ergun equation gives it).
double probe_pressure_gradient(const Grid& grid, std::span<const double> pressure, double y_low,
                               double y_high);

/// The pressure drop over the whole gas domain [Pa]: the mean pressure over the lowest
/// layer of cell centres minus that over the highest (positive when the pressure falls
/// upwards).
double domain_pressure_drop(const Grid& grid, std::span<const double> pressure);

/// Porosity of the slab `y_low` <= y < `y_high` over the box's x-z extent, counting each
/// particle's volume `volume[i]` [m^3] where its centre lies [-]. A slab many diameters
/// thick makes the centre rule exact to the few grains that straddle its faces.
double slab_porosity(const Grid& grid, std::span<const Vec3> position,
                     std::span<const double> volume, double y_low, double y_high);

/// The entries of `values` whose time `time[k]` is at least half of `end` [s] (the
/// second half of a run that ended at `end`).
std::vector<double> second_half(std::span<const double> time, std::span<const double> values,
                                double end);

/// Arithmetic mean (0 for no values).
double mean(std::span<const double> values);

/// Sample standard deviation, divisor n - 1 (0 for fewer than two values).
double sample_std(std::span<const double> values);

}  // namespace cgc::coupling
