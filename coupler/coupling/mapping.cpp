#include "coupling/mapping.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/sphere.hpp"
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
      h_(grid.spacing()),
      inv_h_{1.0 / h_.x, 1.0 / h_.y, 1.0 / h_.z},
      scheme_(resolve_scheme(params)),
      floor_(check_floor(params.porosity_floor)),
      smoother_(grid, resolve_sigma(params, max_diameter)),
      sum_(grid.cells(), kComp) {
  CGC_ASSERT(grid.nx >= 1 && grid.ny >= 1 && grid.nz >= 1, "grid needs at least one cell per axis");
  const Vec3 h = grid.spacing();
  CGC_ASSERT(h.x > 0.0 && h.y > 0.0 && h.z > 0.0, "grid box must have hi > lo on every axis");
  scratch_.resize(sum_.chunks());
  chunk_volume_.assign(sum_.chunks(), 0.0);
  raw_.assign(grid.cells() * kComp, 0.0);
  packed_.assign(grid.cells() * kComp, 0.0);
  work_.assign(grid.cells() * kComp, 0.0);
  fields_.porosity.assign(grid.cells(), 1.0);
  fields_.solid_volume.assign(grid.cells(), 0.0);
  fields_.solid_velocity.assign(grid.cells(), Vec3{});
}

void Mapper::add_centre(const Vec3& p, double r, const Vec3& v, double sign, double* buf) const {
  const double vp = sign * sphere_volume(r);
  const std::size_t c = grid_.index(cell_of(p.x, grid_.lo.x, inv_h_.x, grid_.nx),
                                    cell_of(p.y, grid_.lo.y, inv_h_.y, grid_.ny),
                                    cell_of(p.z, grid_.lo.z, inv_h_.z, grid_.nz));
  double* dst = buf + c * kComp;
  dst[0] += vp;
  dst[1] += vp * v.x;
  dst[2] += vp * v.y;
  dst[3] += vp * v.z;
}

void Mapper::add_divided(const Vec3& p, double r, const Vec3& v, double sign, double* buf,
                         Scratch& s) const {
  const int n[3] = {grid_.nx, grid_.ny, grid_.nz};
  int first[3], count[3];
  for (int a = 0; a < 3; ++a) {
    const int i0 = cell_of(p[a] - r, grid_.lo[a], inv_h_[a], n[a]);
    const int i1 = cell_of(p[a] + r, grid_.lo[a], inv_h_[a], n[a]);
    first[a] = i0;
    count[a] = i1 - i0 + 1;
  }
  // Fast path: at most one face per axis strictly inside the sphere (always so when the
  // diameter is below the cell size): the exact octant volumes of sphere_overlap, with the
  // same face coordinates and the same classification as sphere_block_overlaps.
  if (count[0] <= 2 && count[1] <= 2 && count[2] <= 2) {
    double t[3];
    int cell[3][2];
    bool ok = true;
    for (int a = 0; a < 3; ++a) {
      // Faces of the block (a third one at +infinity when the block has one cell); written
      // with selects rather than branches, the geometry being random.
      const int i0 = first[a];
      const double lo = grid_.lo[a], hi = grid_.hi[a], ha = h_[a], pa = p[a];
      const double f0 = ((i0 == n[a]) ? hi : lo + i0 * ha) - pa;
      const double f1 = ((i0 + 1 == n[a]) ? hi : lo + (i0 + 1) * ha) - pa;
      const double f2 =
          count[a] == 2 ? ((i0 + 2 == n[a]) ? hi : lo + (i0 + 2) * ha) - pa : std::numeric_limits<double>::infinity();
      const bool c0 = (f0 > -r) & (f0 < r), c1 = (f1 > -r) & (f1 < r), c2 = (f2 > -r) & (f2 < r);
      const int interior = int{c0} + int{c1} + int{c2};
      ok &= interior <= 1;
      const int idx = c0 ? 0 : (c1 ? 1 : 2);
      const double tf = c0 ? f0 : (c1 ? f1 : f2);
      const bool has = interior == 1;
      t[a] = has ? tf : -r;
      // Cut: the cells below and above the face (-1 outside the block). Uncut: the cell
      // holding the sphere (the second one only if the middle face lies below it).
      cell[a][0] = (has & (idx > 0)) ? i0 + idx - 1 : -1;
      cell[a][1] = has ? ((idx < count[a]) ? i0 + idx : -1) : i0 + ((count[a] == 2) & (f1 <= -r) ? 1 : 0);
    }
    if (ok) {
      const double vp = sphere_volume(r);
      double o[8];
      const int ncut = int{t[0] > -r} + int{t[1] > -r} + int{t[2] > -r};
      if (ncut <= 1) {
        // At most one cut axis (most spheres): the exact caps below and above the face, or
        // the whole sphere in one cell (t = -r gives no volume below). Branch-free: a cell
        // outside the block gets weight 0, added to the other cell.
        const int ax = t[1] > -r ? 1 : (t[2] > -r ? 2 : 0);
        const double below = sphere_volume_below(r, t[ax]);
        const bool va = cell[ax][1] >= 0, vb = cell[ax][0] >= 0;
        const double wa = va ? vp - below : 0.0, wb = vb ? below : 0.0;
        const double total = wb + wa;
        CGC_ASSERT(total > 0.0, "sphere has no overlap with the grid");
        const double scale = (sign * vp) / total;
        int ijk[3] = {cell[0][1], cell[1][1], cell[2][1]};
        const std::size_t ia = grid_.index(ijk[0], ijk[1], ijk[2]);
        ijk[ax] = cell[ax][0];
        const std::size_t ib = grid_.index(ijk[0], ijk[1], ijk[2]);
        const std::size_t cells2[2] = {vb ? ib : ia, va ? ia : ib};
        const double w2[2] = {wb * scale, wa * scale};
        for (int q = 0; q < 2; ++q) {
          double* dst = buf + cells2[q] * kComp;
          const double vc = w2[q];
          dst[0] += vc;
          dst[1] += vc * v.x;
          dst[2] += vc * v.y;
          dst[3] += vc * v.z;
        }
        return;
      }
      detail::sphere_octant_volumes(r, t[0], t[1], t[2], o);
      double total = 0.0;
      for (int i = 0; i < 8; ++i) {
        if (cell[0][i & 1] < 0 || cell[1][(i >> 1) & 1] < 0 || cell[2][(i >> 2) & 1] < 0) o[i] = 0.0;
        total += o[i];
      }
      CGC_ASSERT(total > 0.0, "sphere has no overlap with the grid");
      const double scale = (sign * vp) / total;
      for (int i = 0; i < 8; ++i) {
        const double w = o[i];
        if (w == 0.0) continue;
        const double vc = w * scale;
        double* dst = buf + grid_.index(cell[0][i & 1], cell[1][(i >> 1) & 1], cell[2][(i >> 2) & 1]) * kComp;
        dst[0] += vc;
        dst[1] += vc * v.x;
        dst[2] += vc * v.y;
        dst[3] += vc * v.z;
      }
      return;
    }
  }
  // Small blocks (the sphere spans at most 3 cells per axis) use stack storage.
  constexpr int kSmall = 3;
  const bool small = count[0] <= kSmall && count[1] <= kSmall && count[2] <= kSmall;
  double fs[3][kSmall + 1];
  double vs[kSmall * kSmall * kSmall];
  std::vector<double>* faces[3] = {&s.xf, &s.yf, &s.zf};
  double* fp[3];
  for (int a = 0; a < 3; ++a) {
    if (small) {
      fp[a] = fs[a];
    } else {
      faces[a]->resize(static_cast<std::size_t>(count[a] + 1));
      fp[a] = faces[a]->data();
    }
    const int i0 = first[a];
    for (int i = 0; i <= count[a]; ++i) {
      // The outermost faces are walls when the block touches the box boundary.
      const double face = (i0 + i == n[a]) ? grid_.hi[a] : grid_.lo[a] + (i0 + i) * h_[a];
      fp[a][i] = face - p[a];
    }
  }
  const auto cells = static_cast<std::size_t>(count[0] * count[1] * count[2]);
  double* vol = vs;
  if (!small) {
    s.vol.resize(cells);
    vol = s.vol.data();
  }
  sphere_block_overlaps(r, std::span<const double>(fp[0], static_cast<std::size_t>(count[0] + 1)),
                        std::span<const double>(fp[1], static_cast<std::size_t>(count[1] + 1)),
                        std::span<const double>(fp[2], static_cast<std::size_t>(count[2] + 1)),
                        std::span<double>(vol, cells));
  double total = 0.0;
  for (std::size_t c = 0; c < cells; ++c) total += vol[c];
  CGC_ASSERT(total > 0.0, "sphere has no overlap with the grid");
  const double vp = sphere_volume(r);
  const double scale = (sign * vp) / total;
  const std::size_t sy = static_cast<std::size_t>(grid_.nx), sz = sy * static_cast<std::size_t>(grid_.ny);
  const std::size_t base = grid_.index(first[0], first[1], first[2]);
  std::size_t c = 0;
  for (int k = 0; k < count[2]; ++k)
    for (int j = 0; j < count[1]; ++j) {
      double* row = buf + (base + static_cast<std::size_t>(j) * sy + static_cast<std::size_t>(k) * sz) * kComp;
      for (int i = 0; i < count[0]; ++i, ++c) {
        const double w = vol[c];
        if (w == 0.0) continue;
        const double vc = w * scale;
        double* dst = row + static_cast<std::size_t>(i) * kComp;
        dst[0] += vc;
        dst[1] += vc * v.x;
        dst[2] += vc * v.y;
        dst[3] += vc * v.z;
      }
    }
}

const CellFields& Mapper::map(const ParticleSet& particles) {
  check_particles(particles, grid_.lo, grid_.hi);
  const std::size_t n = particles.size();
  sum_.clear();
  const auto chunks = static_cast<std::int64_t>(sum_.chunks());
#pragma omp parallel for schedule(dynamic, 1) if (static_cast<std::int64_t>(n) >= kParallelMinParticles)
  for (std::int64_t kk = 0; kk < chunks; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    double* buf = sum_.chunk(k);
    const auto [first, last] = sum_.range(k, n);
    double volume = 0.0;
    for (std::size_t q = first; q < last; ++q) {
      if (particles.gone(q)) continue;
      const Vec3& p = particles.positions[q];
      const Vec3& v = particles.velocities[q];
      const double r = particles.radii[q];
      volume += sphere_volume(r);
      add(p, r, v, 1.0, buf, scratch_[k]);
    }
    chunk_volume_[k] = volume;
  }
  sum_.reduce(raw_);
  return finish();
}

const CellFields& Mapper::update(const ParticleSet& particles, std::span<const std::uint32_t> changed,
                                 std::span<const Vec3> from_position, std::span<const Vec3> from_velocity) {
  CGC_ASSERT(from_position.size() == changed.size() && from_velocity.size() == changed.size(),
             "Mapper::update: one old position and velocity per changed particle");
  CGC_ASSERT(raw_.size() == grid_.cells() * kComp, "Mapper::update before any map()");
  check_particles(particles, grid_.lo, grid_.hi, changed);
  double* buf = raw_.data();
  for (std::size_t k = 0; k < changed.size(); ++k) {
    const std::size_t q = changed[k];
    CGC_ASSERT(q < particles.size(), "Mapper::update: a changed index past the particles");
    CGC_ASSERT(!particles.gone(q), "Mapper::update: a particle removed since the last map() (map again)");
    const double r = particles.radii[q];
    add(from_position[k], r, from_velocity[k], -1.0, buf, scratch_[0]);
    add(particles.positions[q], r, particles.velocities[q], 1.0, buf, scratch_[0]);
  }
  return finish();
}

const CellFields& Mapper::finish() {
  const double* cells = raw_.data();
  if (scheme_ == PorosityScheme::kSmoothed) {
    packed_ = raw_;
    smoother_.apply(packed_, kComp, work_);
    cells = packed_.data();
  }

  const double vcell = grid_.cell_volume();
  const auto ncell = static_cast<std::int64_t>(grid_.cells());
  std::int64_t hits = 0;
#pragma omp parallel for schedule(static) reduction(+ : hits) if (ncell >= kParallelMinValues)
  for (std::int64_t ci = 0; ci < ncell; ++ci) {
    const auto c = static_cast<std::size_t>(ci);
    const double* f = cells + c * kComp;
    const double vs = f[0];
    fields_.solid_volume[c] = vs;
    fields_.solid_velocity[c] = vs > 0.0 ? Vec3{f[1] / vs, f[2] / vs, f[3] / vs} : Vec3{};
    const double eps = 1.0 - vs / vcell;
    if (eps < floor_) {
      fields_.porosity[c] = floor_;
      ++hits;
    } else {
      fields_.porosity[c] = eps;
    }
  }
  double particle_volume = 0.0;
  for (double v : chunk_volume_) particle_volume += v;
  double mapped = 0.0, min_raw = 1.0;
  std::size_t min_cell = 0;
  for (std::size_t c = 0; c < fields_.solid_volume.size(); ++c) {  // the lowest porosity and its cell
    const double vs = fields_.solid_volume[c];
    mapped += vs;
    if (const double eps = 1.0 - vs / vcell; eps < min_raw) {
      min_raw = eps;
      min_cell = c;
    }
  }
  fields_.floor_hits = static_cast<std::size_t>(hits);
  fields_.min_raw_porosity = min_raw;
  fields_.min_raw_cell = min_cell;
  fields_.particle_volume = particle_volume;
  fields_.volume_residual = particle_volume > 0.0 ? std::abs(mapped - particle_volume) / particle_volume : 0.0;
  if (fields_.floor_hits > 0 && floor_hits_total_ == 0)
    log::warn("porosity floor ", floor_, " acted on ", fields_.floor_hits,
              " cells (lowest porosity before the floor ", min_raw,
              "); every later hit is counted in CellFields::floor_hits");
  floor_hits_total_ += fields_.floor_hits;
  return fields_;
}

double Mapper::floor_passing(double share) const {
  CGC_ASSERT(share >= 0.0 && share < 1.0, "Mapper::floor_passing: a share in [0, 1)");
  const std::size_t cells = fields_.solid_volume.size();
  if (cells == 0) return 1.0;
  std::vector<double> eps(cells);
  const double vcell = grid_.cell_volume();
  for (std::size_t c = 0; c < cells; ++c) eps[c] = 1.0 - fields_.solid_volume[c] / vcell;
  // At most m cells below the (m+1)-th smallest value, ties included.
  const auto m = std::min(cells - 1, static_cast<std::size_t>(std::floor(share * static_cast<double>(cells))));
  std::nth_element(eps.begin(), eps.begin() + static_cast<std::ptrdiff_t>(m), eps.end());
  return eps[m];
}

template <typename IO, typename M>
void Mapper::image(IO& io, M& m) {
  const std::size_t cells = m.grid_.cells();
  io.item(m.raw_);
  io.sized(m.chunk_volume_.size(), "mapping chunks", m.chunk_volume_);
  io.sized(cells, "cell fields", m.fields_.porosity, m.fields_.solid_volume, m.fields_.solid_velocity);
  io.item(m.fields_.floor_hits, m.fields_.min_raw_porosity, m.fields_.min_raw_cell, m.fields_.particle_volume,
          m.fields_.volume_residual);
  io.item(m.floor_hits_total_);
}

void Mapper::save(ByteWriter& out) const { image(out, *this); }

void Mapper::load(ByteReader& in) {
  image(in, *this);
  if (!(raw_.empty() || raw_.size() == grid_.cells() * kComp)) throw RunError(in.what() + ": a mapping of another grid");
}

}  // namespace cgc::coupling
