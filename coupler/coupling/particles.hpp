#pragma once
// The particle data the coupler hands the mapping and force kernels: non-owning views of
// the coupler's own arrays (no copy per coupling step).
#include <cstddef>
#include <cstdint>
#include <span>

#include "core/vec3.hpp"
#include "coupling/coarse_grain.hpp"

namespace cgc::coupling {

/// Views of N particles' state. All spans have N entries, except fine_diameters, which
/// is empty for a resolved run (every particle represents itself, d_f = 2 r).
struct ParticleSet {
  std::span<const Vec3> positions;         ///< centres [m]
  std::span<const Vec3> velocities;        ///< translational velocities [m/s]
  std::span<const double> radii;           ///< simulated (coarse) radii r = d_c / 2 [m]
  std::span<const double> fine_diameters;  ///< represented fine diameter d_f per particle [m]
  /// Per particle, non-zero: removed (it left the domain through an open face); it is not
  /// mapped, feels no gas force and is not checked. Empty: none removed.
  std::span<const std::uint8_t> removed{};

  /// Number of particles N.
  std::size_t size() const { return positions.size(); }
  /// Particle i left the domain.
  bool gone(std::size_t i) const { return !removed.empty() && removed[i] != 0; }

  /// Coarse-grain identity of particle i: d_c = 2 r_i, d_f = fine_diameters[i] (or d_c).
  CoarseGrain coarse_grain(std::size_t i) const {
    const double d = 2.0 * radii[i];
    return CoarseGrain{d, fine_diameters.empty() ? d : fine_diameters[i]};
  }
};

/// Checks that the spans agree in length and that every particle (but those removed) has a finite centre
/// inside the grid box [lo, hi] (faces included), a finite velocity, a radius > 0 and,
/// when given, 0 < d_f <= d_c. Throws RunError naming the first offending particle (its
/// index, position and the box): a particle outside the grid is a broken invariant of the
/// DEM/grid set-up, never handled silently.
void check_particles(const ParticleSet& particles, const Vec3& lo, const Vec3& hi);
/// The same for the particles `only` (indices) alone.
void check_particles(const ParticleSet& particles, const Vec3& lo, const Vec3& hi,
                     std::span<const std::uint32_t> only);

}  // namespace cgc::coupling
