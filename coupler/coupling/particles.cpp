#include "coupling/particles.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

#include "core/error.hpp"

namespace cgc::coupling {
namespace {

bool inside(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  // Written so that NaN fails.
  return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
}

std::string vec_text(const Vec3& v) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

bool particle_ok(const ParticleSet& particles, std::size_t k, const Vec3& lo, const Vec3& hi) {
  if (particles.gone(k)) return true;
  const double r = particles.radii[k];
  bool ok = inside(particles.positions[k], lo, hi) && finite(particles.velocities[k]) && std::isfinite(r) && r > 0.0;
  if (ok && !particles.fine_diameters.empty()) {
    const double df = particles.fine_diameters[k];
    ok = std::isfinite(df) && df > 0.0 && df <= 2.0 * r * (1.0 + 1e-12);
  }
  return ok;
}

[[noreturn]] void report_bad(const ParticleSet& particles, std::size_t k, const Vec3& lo, const Vec3& hi) {
  std::ostringstream s;
  s.precision(17);
  s << "particle " << k << " at " << vec_text(particles.positions[k]) << " m, velocity "
    << vec_text(particles.velocities[k]) << " m/s, radius " << particles.radii[k] << " m";
  if (!particles.fine_diameters.empty()) s << ", fine diameter " << particles.fine_diameters[k] << " m";
  if (!inside(particles.positions[k], lo, hi))
    s << " lies outside the grid box " << vec_text(lo) << " to " << vec_text(hi) << " m";
  else
    s << " has a non-finite value or a radius/fine diameter out of range (r > 0, 0 < d_f <= 2r)";
  throw RunError(s.str());
}

}  // namespace

void check_particles(const ParticleSet& particles, const Vec3& lo, const Vec3& hi) {
  const std::size_t n = particles.size();
  CGC_ASSERT(particles.velocities.size() == n && particles.radii.size() == n &&
                 (particles.fine_diameters.empty() || particles.fine_diameters.size() == n),
             "ParticleSet spans differ in length");
  CGC_ASSERT(particles.removed.empty() || particles.removed.size() == n, "ParticleSet.removed has the wrong length");
  // Parallel scan for the lowest bad index (an integer min: order-independent).
  std::int64_t first_bad = std::numeric_limits<std::int64_t>::max();
  const auto count = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (count >= 4096)
  for (std::int64_t i = 0; i < count; ++i)
    if (!particle_ok(particles, static_cast<std::size_t>(i), lo, hi) && i < first_bad) first_bad = i;
  if (first_bad == std::numeric_limits<std::int64_t>::max()) return;
  report_bad(particles, static_cast<std::size_t>(first_bad), lo, hi);
}

void check_particles(const ParticleSet& particles, const Vec3& lo, const Vec3& hi,
                     std::span<const std::uint32_t> only) {
  for (std::uint32_t k : only) {
    CGC_ASSERT(k < particles.size(), "a particle index past the ParticleSet");
    if (!particle_ok(particles, k, lo, hi)) report_bad(particles, k, lo, hi);
  }
}

}  // namespace cgc::coupling
