#pragma once
// Points on a regular (simple cubic) lattice inside an axis-aligned region, with an
// optional small deterministic jitter. The coupler uses it to create the initial
// particles of a bed "on a regular grid at the top of the domain" (PAPER.md §4); it
// returns positions only, so cgc_core stays free of particle types.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace cgc {

/// Which layers of the lattice are filled first when fewer points than the region holds
/// are asked for.
enum class LatticeFill {
  kBottomUp,  ///< lowest layer (smallest y) first
  kTopDown,   ///< highest layer first: the points sit as high as the region allows
};

/// A regular lattice in a region.
///
/// The region is split into `floor((hi - lo) / spacing)` cells per axis (the spare length
/// shared equally at both ends) and one point is put at each cell centre, so every point
/// is at least `spacing / 2 - jitter` from the region's faces. A sphere of diameter
/// `d <= spacing - 2 * jitter` centred on a point therefore lies inside the region and
/// overlaps no sphere on another point (neighbours are at least `spacing - 2 * jitter`
/// apart).
struct LatticeSpec {
  Vec3 lo, hi;                 ///< region corners [m]
  double spacing = 0.0;        ///< centre-to-centre distance along each axis [m]
  std::size_t count = 0;       ///< points wanted; 0 fills the whole region
  LatticeFill fill = LatticeFill::kTopDown;  ///< which layers come first
  double jitter = 0.0;         ///< largest random shift per axis [m], in [0, spacing / 2)
  std::uint64_t seed = 0;      ///< seed of the jitter (same seed, same points)
};

/// Number of points the region of `spec` holds (count ignored).
std::size_t lattice_capacity(const LatticeSpec& spec);

/// The lattice points, layer by layer in y (in `spec.fill` order), then z, then x.
/// Throws InputError naming `field` when the spacing or jitter is out of range, the
/// region is inverted, or `count` exceeds the capacity (the message gives both numbers).
std::vector<Vec3> lattice_positions(const LatticeSpec& spec, const std::string& field = "fill");

}  // namespace cgc
