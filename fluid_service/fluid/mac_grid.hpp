#pragma once
// The staggered (marker-and-cell, MAC) arrangement on a cgc::Grid (Harlow & Welch 1965,
// Phys. Fluids 8, 2182): pressure, porosity and the exchange coefficient at cell centres;
// the velocity component along axis a on the faces normal to a. Faces normal to a form
// one "family" with one more face than cells along a.
#include <array>
#include <cstddef>
#include <vector>

#include "core/grid.hpp"

namespace cgc::fluid {

/// Index arithmetic of the faces normal to one axis.
struct FaceFamily {
  int axis = 0;            ///< 0 x, 1 y, 2 z
  std::array<int, 3> n{};  ///< face counts along x, y, z (cells + 1 along `axis`)

  /// Number of faces in the family.
  std::size_t size() const {
    return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) *
           static_cast<std::size_t>(n[2]);
  }
  /// Flat index of face (i, j, k): i + n_x (j + n_y k).
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n[0]) *
               (static_cast<std::size_t>(j) +
                static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(k));
  }
  /// Flat index of the face at integer coordinates `c`.
  std::size_t index(const std::array<int, 3>& c) const { return index(c[0], c[1], c[2]); }
};

/// A grid with its three face families and the metric of a cell.
struct MacGrid {
  /// Builds the families of `g` (which must have at least one cell per direction).
  explicit MacGrid(const Grid& g);

  Grid grid;                        ///< the cell grid
  std::array<int, 3> n{};           ///< cells along x, y, z
  std::array<double, 3> h{};        ///< cell size along x, y, z [m]
  std::array<double, 3> area{};     ///< area of a face normal to x, y, z [m^2]
  double volume = 0.0;              ///< cell volume [m^3]
  std::array<FaceFamily, 3> faces;  ///< the face families normal to x, y, z

  /// Flat cell index of (i, j, k) (the grid's convention).
  std::size_t cell(int i, int j, int k) const { return grid.index(i, j, k); }
  /// Flat cell index of integer coordinates `c`.
  std::size_t cell(const std::array<int, 3>& c) const { return grid.index(c[0], c[1], c[2]); }
};

/// One value per face of each family (x, y, z), e.g. a velocity component [m/s].
using FaceArrays = std::array<std::vector<double>, 3>;

/// Face arrays of `mg` filled with `value`.
FaceArrays make_face_arrays(const MacGrid& mg, double value = 0.0);

}  // namespace cgc::fluid
