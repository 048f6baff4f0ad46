#include "coupling/measure.hpp"

#include <algorithm>
#include <cmath>

namespace cgc::coupling {

double plane_pressure(const Grid& grid, std::span<const double> pressure, double y) {
  const double hy = (grid.hi.y - grid.lo.y) / grid.ny;
  const double f = std::clamp((y - grid.lo.y) / hy - 0.5, 0.0, static_cast<double>(grid.ny - 1));
  const int j0 = std::min(static_cast<int>(f), grid.ny - 1), j1 = std::min(j0 + 1, grid.ny - 1);
  const double w = f - j0;
  double sum = 0.0;
  for (int k = 0; k < grid.nz; ++k)
    for (int i = 0; i < grid.nx; ++i)
      sum += (1.0 - w) * pressure[grid.index(i, j0, k)] + w * pressure[grid.index(i, j1, k)];
  return sum / (static_cast<double>(grid.nx) * grid.nz);
}

double probe_pressure_gradient(const Grid& grid, std::span<const double> pressure, double y_low,
                               double y_high) {
  return -(plane_pressure(grid, pressure, y_high) - plane_pressure(grid, pressure, y_low)) /
         (y_high - y_low);
}

double domain_pressure_drop(const Grid& grid, std::span<const double> pressure) {
  // The box's floor and lid lie beyond the outer centres: plane_pressure takes those
  // layers there exactly, with no interpolation weight to round.
  return plane_pressure(grid, pressure, grid.lo.y) - plane_pressure(grid, pressure, grid.hi.y);
}

double slab_porosity(const Grid& grid, std::span<const Vec3> position,
                     std::span<const double> volume, double y_low, double y_high) {
  double solid = 0.0;
  for (std::size_t i = 0; i < position.size(); ++i)
    if (position[i].y >= y_low && position[i].y < y_high) solid += volume[i];
  const double area = (grid.hi.x - grid.lo.x) * (grid.hi.z - grid.lo.z);
  return 1.0 - solid / (area * (y_high - y_low));
}

std::vector<double> second_half(std::span<const double> time, std::span<const double> values,
                                double end) {
  const double half = 0.5 * end;
  std::vector<double> kept;
  for (std::size_t k = 0; k < values.size(); ++k)
    if (time[k] >= half) kept.push_back(values[k]);
  return kept;
}

double mean(std::span<const double> values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

double sample_std(std::span<const double> values) {
  if (values.size() < 2) return 0.0;
  const double m = mean(values);
  double sum2 = 0.0;
  for (double v : values) sum2 += (v - m) * (v - m);
  return std::sqrt(sum2 / static_cast<double>(values.size() - 1));
}

}  // namespace cgc::coupling
