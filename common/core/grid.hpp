#pragma once
// The structured grid shared by the gas solver and the coupler's mapping: an axis-aligned
// box split into nx x ny x nz equal cells. Cell (i, j, k) has flat index
// i + nx * (j + ny * k); y is up.
#include <array>
#include <cstddef>

#include "core/vec3.hpp"

namespace cgc {

struct Grid {
  int nx = 1, ny = 1, nz = 1;
  Vec3 lo, hi;  ///< box corners [m]

  std::size_t cells() const { return static_cast<std::size_t>(nx) * ny * nz; }
  Vec3 spacing() const { return {(hi.x - lo.x) / nx, (hi.y - lo.y) / ny, (hi.z - lo.z) / nz}; }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(nx) * (static_cast<std::size_t>(j) +
                                           static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
  }
  /// The (i, j, k) of flat index `c`.
  std::array<int, 3> ijk(std::size_t c) const {
    const std::size_t layer = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
    return {static_cast<int>(c % static_cast<std::size_t>(nx)),
            static_cast<int>(c % layer / static_cast<std::size_t>(nx)), static_cast<int>(c / layer)};
  }
  double cell_volume() const {
    const Vec3 h = spacing();
    return h.x * h.y * h.z;
  }
};

}  // namespace cgc
