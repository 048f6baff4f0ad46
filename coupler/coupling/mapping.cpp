#include "coupling/mapping.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "core/log.hpp"
#include "coupling/sphere_overlap.hpp"

namespace cgc::coupling {
namespace {

constexpr std::size_t kComp = 4;  // volume, volume * velocity (x, y, z)

PorosityScheme resolve_scheme(const MappingParams& p) {
  return porosity_schemes().make(p.scheme, "coupling.porosity_scheme");
}

double resolve_sigma(const MappingParams& p, double max_diameter) {
  if (resolve_scheme(p) != PorosityScheme::kSmoothed) return 0.0;
  if (!std::isfinite(p.smoothing_length))
    throw InputError("coupling.smoothing_length", "must be a finite length [m] (<= 0 for the default)");
  if (p.smoothing_length > 0.0) return 0.5 * p.smoothing_length;
  if (!(max_diameter > 0.0) || !std::isfinite(max_diameter))
    throw InputError("coupling.smoothing_length",
                     "must be > 0 [m]: the default (2.5 particle diameters) needs the particle diameter");
  return 0.5 * 2.5 * max_diameter;
}

double check_floor(double floor) {
  if (!(floor > 0.0 && floor < 1.0)) {
    std::ostringstream s;
    s << "must be in (0, 1), got " << floor;
    throw InputError("coupling.porosity_floor", s.str());
  }
  return floor;
}

// Cell index along one axis of a coordinate inside [lo, lo + n h], clamped to [0, n-1].
int cell_of(double x, double lo, double inv_h, int n) {
  const double s = (x - lo) * inv_h;
  if (!(s > 0.0)) return 0;
  const int i = static_cast<int>(s);
  return i >= n ? n - 1 : i;
}

}  // namespace

const Registry<PorosityScheme>& porosity_schemes() {
  static const Registry<PorosityScheme> registry = [] {
    Registry<PorosityScheme> r;
    r.add("centre", [] { return PorosityScheme::kCentre; }, "volume to the cell of the centre");
    r.add("divided", [] { return PorosityScheme::kDivided; }, "volume split by sphere-cell overlap");
    r.add("smoothed", [] { return PorosityScheme::kSmoothed; },
          "divided, then Gaussian smoothing with reflecting walls");
    return r;
  }();
  return registry;
}

std::string recommended_scheme(const Grid& grid, double diameter) {
  const Vec3 h = grid.spacing();
  const double h_min = std::min({h.x, h.y, h.z});
  return diameter > 0.4 * h_min ? "smoothed" : "centre";
}

Mapper::Mapper(const Grid& grid, const MappingParams& params, double max_diameter)
    : grid_(grid),
      scheme_(resolve_scheme(params)),
      floor_(check_floor(params.porosity_floor)),
      smoother_(grid, resolve_sigma(params, max_diameter)),
      sum_(grid.cells(), kComp) {
  CGC_ASSERT(grid.nx >= 1 && grid.ny >= 1 && grid.nz >= 1, "grid needs at least one cell per axis");
  const Vec3 h = grid.spacing();
  CGC_ASSERT(h.x > 0.0 && h.y > 0.0 && h.z > 0.0, "grid box must have hi > lo on every axis");
  scratch_.resize(sum_.chunks());
  chunk_volume_.assign(sum_.chunks(), 0.0);
  packed_.assign(grid.cells() * kComp, 0.0);
  work_.assign(grid.cells() * kComp, 0.0);
  fields_.porosity.assign(grid.cells(), 1.0);
  fields_.solid_volume.assign(grid.cells(), 0.0);
  fields_.solid_velocity.assign(grid.cells(), Vec3{});
}

void Mapper::add_divided(const Vec3& p, double r, const Vec3& v, double* buf, Scratch& s) const {
  const Vec3 h = grid_.spacing();
  const int n[3] = {grid_.nx, grid_.ny, grid_.nz};
  int first[3], count[3];
  std::vector<double>* faces[3] = {&s.xf, &s.yf, &s.zf};
  for (int a = 0; a < 3; ++a) {
    const double inv_h = 1.0 / h[a];
    const int i0 = cell_of(p[a] - r, grid_.lo[a], inv_h, n[a]);
    const int i1 = cell_of(p[a] + r, grid_.lo[a], inv_h, n[a]);
    first[a] = i0;
    count[a] = i1 - i0 + 1;
    auto& f = *faces[a];
    f.resize(static_cast<std::size_t>(count[a] + 1));
    for (int i = 0; i <= count[a]; ++i) {
      // The outermost faces are walls when the block touches the box boundary.
      const double face = (i0 + i == n[a]) ? grid_.hi[a] : grid_.lo[a] + (i0 + i) * h[a];
      f[static_cast<std::size_t>(i)] = face - p[a];
    }
  }
  const auto cells = static_cast<std::size_t>(count[0] * count[1] * count[2]);
  s.vol.resize(cells);
  sphere_block_overlaps(r, s.xf, s.yf, s.zf, s.vol);
  double total = 0.0;
  for (double w : s.vol) total += w;
  CGC_ASSERT(total > 0.0, "sphere has no overlap with the grid");
  const double vp = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double scale = vp / total;
  std::size_t c = 0;
  for (int k = 0; k < count[2]; ++k)
    for (int j = 0; j < count[1]; ++j)
      for (int i = 0; i < count[0]; ++i, ++c) {
        const double w = s.vol[c];
        if (w == 0.0) continue;
        const double vol = w * scale;
        double* dst = buf + grid_.index(first[0] + i, first[1] + j, first[2] + k) * kComp;
        dst[0] += vol;
        dst[1] += vol * v.x;
        dst[2] += vol * v.y;
        dst[3] += vol * v.z;
      }
}

const CellFields& Mapper::map(const ParticleSet& particles) {
  check_particles(particles, grid_.lo, grid_.hi);
  const std::size_t n = particles.size();
  const Vec3 h = grid_.spacing();
  const Vec3 inv_h{1.0 / h.x, 1.0 / h.y, 1.0 / h.z};
  sum_.clear();
  const auto chunks = static_cast<std::int64_t>(sum_.chunks());
#pragma omp parallel for schedule(dynamic, 1) if (static_cast<std::int64_t>(n) >= kParallelMinParticles)
  for (std::int64_t kk = 0; kk < chunks; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    double* buf = sum_.chunk(k);
    const auto [first, last] = sum_.range(k, n);
    double volume = 0.0;
    for (std::size_t q = first; q < last; ++q) {
      const Vec3& p = particles.positions[q];
      const Vec3& v = particles.velocities[q];
      const double r = particles.radii[q];
      const double vp = 4.0 / 3.0 * std::numbers::pi * r * r * r;
      volume += vp;
      if (scheme_ == PorosityScheme::kCentre) {
        const std::size_t c = grid_.index(cell_of(p.x, grid_.lo.x, inv_h.x, grid_.nx),
                                          cell_of(p.y, grid_.lo.y, inv_h.y, grid_.ny),
                                          cell_of(p.z, grid_.lo.z, inv_h.z, grid_.nz));
        double* dst = buf + c * kComp;
        dst[0] += vp;
        dst[1] += vp * v.x;
        dst[2] += vp * v.y;
        dst[3] += vp * v.z;
      } else {
        add_divided(p, r, v, buf, scratch_[k]);
      }
    }
    chunk_volume_[k] = volume;
  }
  sum_.reduce(packed_);
  if (scheme_ == PorosityScheme::kSmoothed) smoother_.apply(packed_, kComp, work_);

  const double vcell = grid_.cell_volume();
  const auto ncell = static_cast<std::int64_t>(grid_.cells());
  std::int64_t hits = 0;
  double min_raw = 1.0;
#pragma omp parallel for schedule(static) reduction(+ : hits) reduction(min : min_raw) \
    if (ncell >= kParallelMinValues)
  for (std::int64_t ci = 0; ci < ncell; ++ci) {
    const auto c = static_cast<std::size_t>(ci);
    const double* f = &packed_[c * kComp];
    const double vs = f[0];
    fields_.solid_volume[c] = vs;
    fields_.solid_velocity[c] = vs > 0.0 ? Vec3{f[1] / vs, f[2] / vs, f[3] / vs} : Vec3{};
    const double eps = 1.0 - vs / vcell;
    min_raw = std::min(min_raw, eps);
    if (eps < floor_) {
      fields_.porosity[c] = floor_;
      ++hits;
    } else {
      fields_.porosity[c] = eps;
    }
  }
  double particle_volume = 0.0;
  for (double v : chunk_volume_) particle_volume += v;
  double mapped = 0.0;
  for (double v : fields_.solid_volume) mapped += v;
  fields_.floor_hits = static_cast<std::size_t>(hits);
  fields_.min_raw_porosity = min_raw;
  fields_.particle_volume = particle_volume;
  fields_.volume_residual = particle_volume > 0.0 ? std::abs(mapped - particle_volume) / particle_volume : 0.0;
  if (fields_.floor_hits > 0 && floor_hits_total_ == 0)
    log::warn("porosity floor ", floor_, " acted on ", fields_.floor_hits,
              " cells (lowest porosity before the floor ", min_raw,
              "); every later hit is counted in CellFields::floor_hits");
  floor_hits_total_ += fields_.floor_hits;
  return fields_;
}

}  // namespace cgc::coupling
