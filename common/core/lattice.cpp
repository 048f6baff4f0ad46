#include "core/lattice.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace cgc {
namespace {

// Cells along one axis of the region, at most 2^32 (more than any count asks for; a
// spacing far below the region's size would overflow the cast).
std::size_t cells_along(double lo, double hi, double spacing) {
  if (!(hi > lo)) return 0;
  const double n = std::floor((hi - lo) / spacing * (1.0 + 1e-12));
  return n < 0x1p32 ? static_cast<std::size_t>(n) : std::size_t{1} << 32;
}

// n[0] n[1] n[2] without wrapping: saturated at 2^63.
std::size_t capacity_of(const std::size_t n[3]) {
  constexpr std::size_t kMost = std::size_t{1} << 63;
  std::size_t c = 1;
  for (int a = 0; a < 3; ++a) {
    if (n[a] == 0) return 0;
    c = c > kMost / n[a] ? kMost : c * n[a];
  }
  return c;
}

// SplitMix64 (Steele, Lea & Flood 2014): a tiny generator whose output is fixed by the
// seed on every platform (the standard <random> distributions are not).
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [-1, 1).
  double symmetric() {
    return static_cast<double>(next() >> 11) * 0x1.0p-52 - 1.0;
  }
};

}  // namespace

std::size_t lattice_capacity(const LatticeSpec& spec) {
  if (!(spec.spacing > 0.0)) return 0;
  const std::size_t n[3] = {cells_along(spec.lo.x, spec.hi.x, spec.spacing),
                            cells_along(spec.lo.y, spec.hi.y, spec.spacing),
                            cells_along(spec.lo.z, spec.hi.z, spec.spacing)};
  return capacity_of(n);
}

std::vector<Vec3> lattice_positions(const LatticeSpec& spec, const std::string& field) {
  if (!(spec.spacing > 0.0) || !std::isfinite(spec.spacing)) {
    std::ostringstream m;
    m << "lattice spacing must be positive and finite, got " << spec.spacing << " m";
    throw InputError(field + ".spacing", m.str());
  }
  if (!(spec.jitter >= 0.0) || !(spec.jitter < 0.5 * spec.spacing)) {
    std::ostringstream m;
    m << "jitter must be in [0, spacing / 2) = [0, " << 0.5 * spec.spacing << ") m, got "
      << spec.jitter << " m";
    throw InputError(field + ".jitter", m.str());
  }
  std::size_t n[3];
  double start[3];
  for (int a = 0; a < 3; ++a) {
    n[a] = cells_along(spec.lo[a], spec.hi[a], spec.spacing);
    const double spare = (spec.hi[a] - spec.lo[a]) - static_cast<double>(n[a]) * spec.spacing;
    start[a] = spec.lo[a] + 0.5 * spare + 0.5 * spec.spacing;
  }
  const std::size_t capacity = capacity_of(n);
  const std::size_t count = spec.count == 0 ? capacity : spec.count;
  if (count > capacity || capacity == 0) {
    std::ostringstream m;
    m << "the region holds " << capacity << " lattice points (" << n[0] << " x " << n[1]
      << " x " << n[2] << " at spacing " << spec.spacing << " m), " << count << " asked for";
    throw InputError(field + ".count", m.str());
  }

  std::vector<Vec3> points;
  points.reserve(count);
  SplitMix64 rng{spec.seed};
  for (std::size_t layer = 0; layer < n[1] && points.size() < count; ++layer) {
    const std::size_t j = spec.fill == LatticeFill::kTopDown ? n[1] - 1 - layer : layer;
    for (std::size_t k = 0; k < n[2] && points.size() < count; ++k) {
      for (std::size_t i = 0; i < n[0] && points.size() < count; ++i) {
        Vec3 p{start[0] + static_cast<double>(i) * spec.spacing,
               start[1] + static_cast<double>(j) * spec.spacing,
               start[2] + static_cast<double>(k) * spec.spacing};
        if (spec.jitter > 0.0) {
          p.x += spec.jitter * rng.symmetric();
          p.y += spec.jitter * rng.symmetric();
          p.z += spec.jitter * rng.symmetric();
        }
        points.push_back(p);
      }
    }
  }
  return points;
}

}  // namespace cgc
