#include "coupling/interpolation.hpp"

#include "core/error.hpp"

namespace cgc::coupling {

Interpolator::Interpolator(const Grid& grid) : grid_(grid) {
  CGC_ASSERT(grid.nx >= 1 && grid.ny >= 1 && grid.nz >= 1, "grid needs at least one cell per axis");
  const Vec3 h = grid.spacing();
  const int n[3] = {grid.nx, grid.ny, grid.nz};
  for (int a = 0; a < 3; ++a) {
    CGC_ASSERT(h[a] > 0.0, "grid box must have hi > lo on every axis");
    axes_[static_cast<std::size_t>(a)] = Axis{grid.lo[a], 1.0 / h[a], n[a]};
  }
}

}  // namespace cgc::coupling
