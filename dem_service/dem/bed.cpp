#include "dem/bed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/motion.hpp"
#include "core/sphere.hpp"

namespace cgc::dem {

double surface_height(const std::vector<Vec3>& x, const std::vector<double>& r,
                      const Walls& box, double column) {
  if (x.empty()) return 0.0;
  const double lx = box.hi.x - box.lo.x, lz = box.hi.z - box.lo.z;
  const int nx = column > 0.0 && lx > column ? static_cast<int>(lx / column) : 1;
  const int nz = column > 0.0 && lz > column ? static_cast<int>(lz / column) : 1;
  auto col = [](double v, double lo, double len, int n) {
    if (n == 1 || !(v > lo)) return 0;
    const int i = static_cast<int>((v - lo) / len * n);
    return std::min(i, n - 1);
  };
  std::vector<double> top(static_cast<std::size_t>(nx) * static_cast<std::size_t>(nz),
                          -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::size_t c = static_cast<std::size_t>(col(x[i].x, box.lo.x, lx, nx)) +
                          static_cast<std::size_t>(nx) *
                              static_cast<std::size_t>(col(x[i].z, box.lo.z, lz, nz));
    top[c] = std::max(top[c], x[i].y + r[i]);
  }
  double sum = 0.0;
  int used = 0;
  for (double t : top)
    if (std::isfinite(t)) { sum += t; ++used; }
  return sum / used;
}

SettleResult settle(Solver& solver, const SettleCriteria& criteria) {
  SettleResult result;
  std::vector<double> mass = solver.masses();
  std::size_t seen = 0;  // removals whose mass is already zeroed
  while (result.steps < criteria.max_steps) {
    solver.advance(criteria.check_interval);
    result.steps += criteria.check_interval;
    // A grain that left keeps the velocity it left with: it counts no more.
    const std::vector<Removal>& left = solver.removed();
    for (; seen < left.size(); ++seen) mass[left[seen].id] = 0.0;
    const std::vector<Vec3> v = solver.velocities();
    result.rms_speed = rms_speed(v, [&](std::size_t i) { return mass[i]; });
    if (result.rms_speed < criteria.rms_speed) {
      result.settled = true;
      break;
    }
  }
  return result;
}

BedSummary measure_bed(const Solver& solver) { return measure_bed(solver, solver.diagnostics()); }

BedSummary measure_bed(const Solver& solver, const Diagnostics& d) {
  std::vector<double> r = solver.radii();
  if (!solver.removed().empty()) {  // the bed is what is left in the box
    for (const Removal& g : solver.removed()) r[g.id] = 0.0;
    std::erase(r, 0.0);
  }
  return measure_bed(r, solver.params().walls, d);
}

BedSummary measure_bed(const std::vector<double>& r, const Walls& box, const Diagnostics& d) {
  BedSummary s;
  s.particles = r.size();
  for (double ri : r) s.particle_volume += sphere_volume(ri);
  s.floor = box.lo.y;
  s.bed_height = d.bed_height - box.lo.y;
  const double area = (box.hi.x - box.lo.x) * (box.hi.z - box.lo.z);
  s.bulk_packing = s.bed_height > 0.0 ? s.particle_volume / (area * s.bed_height) : 0.0;
  s.mean_contacts = d.mean_contacts;
  s.max_overlap_ratio = d.max_overlap_ratio;
  return s;
}

}  // namespace cgc::dem
