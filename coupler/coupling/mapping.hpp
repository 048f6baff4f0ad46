#pragma once
// Particles to grid (DESIGN.md "Porosity mapping to offer"): porosity, solid volume and
// volume-weighted solid velocity per cell. Built once per grid and parameters; map() runs
// every coupling step without allocating once the buffers have their size.
//
// Schemes (`coupling.porosity_scheme`):
//   centre   : a particle's volume goes to the cell holding its centre.
//   divided  : a sphere's volume is split by its overlap with the cells
//              (sphere_overlap.hpp; weights normalised to sum 1). The part of a sphere
//              beyond a wall is shared among its in-box cells in proportion to their
//              overlaps, so no volume leaves the box.
//   smoothed : `divided`, then a Gaussian of standard deviation smoothing_length / 2
//              with reflecting walls (smoothing.hpp). Default smoothing_length: 2.5
//              particle diameters (DESIGN.md: 2 to 3 coarse diameters for grains larger
//              than about 0.4 cells).
// In every scheme the mapped solid volume equals the particles' volume to round-off;
// CellFields::volume_residual says by how much.
//
// Porosity floor: eps = max(1 - V_solid / V_cell, porosity_floor). It is a configured
// limiter, never silent: each cell it acts on is counted (CellFields::floor_hits, and a
// running total in Mapper::floor_hits_total()), and the first time it acts the Mapper logs
// a warning. solid_volume stays unlimited.
//
// Particles whose centre lies outside the grid box are a RunError naming the particle
// (check_particles in particles.hpp).
//
// The scheme shapes the porosity and the volume-weighted solid velocity. The momentum
// exchange (beta per cell) is spread with the trilinear interpolation weights instead,
// whatever the scheme, so that it is exactly consistent with the drag (forces.hpp).
#include <cstddef>
#include <span>
#include <cstdint>
#include <string>
#include <vector>

#include "core/bytes.hpp"
#include "core/grid.hpp"
#include "core/registry.hpp"
#include "core/vec3.hpp"
#include "coupling/chunked_sum.hpp"
#include "coupling/particles.hpp"
#include "coupling/smoothing.hpp"

namespace cgc::coupling {

/// The porosity schemes.
enum class PorosityScheme { kCentre, kDivided, kSmoothed };

/// The porosity schemes by scene name: centre, divided, smoothed.
const Registry<PorosityScheme>& porosity_schemes();

/// Mapping parameters from the scene.
struct MappingParams {
  std::string scheme = "divided";  ///< centre | divided | smoothed (`coupling.porosity_scheme`)
  /// Smoothing length l [m] of `smoothed` (Gaussian sigma = l / 2); <= 0 picks the
  /// default 2.5 x the largest particle diameter (`coupling.smoothing_length`).
  double smoothing_length = 0.0;
  /// Lower bound on the porosity handed to the gas, in (0, 1) [-] (`coupling.porosity_floor`).
  double porosity_floor = 0.1;
};

/// What the mapping produces per cell (cell index as Grid::index).
struct CellFields {
  std::vector<double> porosity;      ///< eps, after the floor [-]
  std::vector<double> solid_volume;  ///< solid volume in the cell, not limited [m^3]
  std::vector<Vec3> solid_velocity;  ///< volume-weighted mean particle velocity; 0 where empty [m/s]
  std::size_t floor_hits = 0;        ///< cells where the floor acted in this call
  double min_raw_porosity = 1.0;     ///< smallest porosity before the floor [-]
  std::size_t min_raw_cell = 0;      ///< the cell where it is (the lowest index on a tie)
  double particle_volume = 0.0;      ///< sum of the particles' volumes 4/3 pi r^3 [m^3]
  double volume_residual = 0.0;      ///< |sum solid_volume - particle_volume| / particle_volume [-]
};

/// The scheme DESIGN.md recommends for grains of diameter `diameter` [m] on `grid`:
/// "smoothed" when the grain is larger than 0.4 of the smallest cell size, else "centre".
std::string recommended_scheme(const Grid& grid, double diameter);

/// Particles-to-grid mapping for one grid and one set of parameters.
class Mapper {
 public:
  /// Validates `params` (InputError naming `coupling.porosity_scheme`,
  /// `coupling.porosity_floor` or `coupling.smoothing_length`) and precomputes the
  /// smoothing kernels. `max_diameter` [m] (the largest simulated particle diameter)
  /// sets the default smoothing length.
  Mapper(const Grid& grid, const MappingParams& params, double max_diameter = 0.0);

  /// Maps the particles; returns fields owned by the Mapper (valid until the next call).
  const CellFields& map(const ParticleSet& particles);

  /// Brings the last map() (or update()) up to date when only the particles `changed`
  /// (indices into `particles`, which holds their new state) have moved or changed speed,
  /// from `from_position` and `from_velocity` (one per changed particle): their old share
  /// is taken out of the cells and the new one put in, in the order given, then smoothed
  /// and turned into porosity as map() does. Equal to map() up to round-off (the sums are
  /// formed in another order); the same inputs give the same bits on any thread count.
  const CellFields& update(const ParticleSet& particles, std::span<const std::uint32_t> changed,
                           std::span<const Vec3> from_position, std::span<const Vec3> from_velocity);

  /// Cells the floor has acted on over all calls so far.
  std::size_t floor_hits_total() const { return floor_hits_total_; }

  /// The largest porosity floor that would have acted on at most `share` (in [0, 1)) of
  /// the cells of the last mapping: its (floor(share x cells) + 1)-th smallest porosity
  /// before the floor (a floor acts on the cells strictly below it). 1 before any mapping.
  double floor_passing(double share) const;

  /// The fields of the last map() or update() (empty before).
  const CellFields& last() const { return fields_; }

  /// Checkpoints: the last mapping as update() continues it (the deposited sums and the
  /// fields), so that a restored Mapper of the same grid and parameters gives the same bits.
  void save(ByteWriter& out) const;
  /// Throws RunError on an image of another grid.
  void load(ByteReader& in);
  /// The scheme in use.
  PorosityScheme scheme() const { return scheme_; }
  /// Smoothing standard deviation in use [m] (0 unless `smoothed`).
  double smoothing_sigma() const { return smoother_.sigma(); }
  /// The porosity floor [-].
  double porosity_floor() const { return floor_; }
  /// The grid.
  const Grid& grid() const { return grid_; }

 private:
  struct Scratch {
    std::vector<double> xf, yf, zf, vol;
  };
  /// Adds `sign` (+1 or -1) times the share of one sphere to the cells of `buf`.
  void add_divided(const Vec3& p, double r, const Vec3& v, double sign, double* buf, Scratch& s) const;
  void add_centre(const Vec3& p, double r, const Vec3& v, double sign, double* buf) const;
  /// The scheme's share (centre, or divided before any smoothing).
  void add(const Vec3& p, double r, const Vec3& v, double sign, double* buf, Scratch& s) const {
    if (scheme_ == PorosityScheme::kCentre) add_centre(p, r, v, sign, buf);
    else add_divided(p, r, v, sign, buf, s);
  }
  /// The checkpoint's layout, for both directions (core/bytes.hpp).
  template <typename IO, typename M>
  static void image(IO& io, M& m);
  /// Smoothing (raw_ into packed_, smoothed scheme) and porosity, with the statistics.
  const CellFields& finish();

  Grid grid_;
  Vec3 h_, inv_h_;  ///< cell size and its inverse per axis
  PorosityScheme scheme_;
  double floor_;
  Smoother smoother_;
  ChunkedSum sum_;
  std::vector<Scratch> scratch_;  ///< one per chunk
  std::vector<double> raw_;       ///< cells x 4: volume, volume x velocity, as deposited
  std::vector<double> packed_;    ///< the same after smoothing (smoothed scheme)
  std::vector<double> work_;
  std::vector<double> chunk_volume_;
  CellFields fields_;
  std::size_t floor_hits_total_ = 0;
};

}  // namespace cgc::coupling
