#pragma once
// Trilinear interpolation on cell centres, and its transpose (distribution). The same
// stencil interpolates the gas to a particle and distributes the particle's exchange
// coefficient back to the cells, which is what makes the momentum exchange exact
// (forces.hpp).
//
// Walls: between a wall and the first cell centre (the outer half-cell) the stencil holds
// the first cell's value along that axis (constant extrapolation; weights stay in [0, 1]
// and sum to 1, so a distributed quantity never leaves the box and no weight is
// negative). Inside, it reproduces fields linear in x, y, z exactly (to round-off).
#include <array>
#include <cmath>
#include <cstdint>

#include "core/grid.hpp"
#include "core/vec3.hpp"

namespace cgc::coupling {

/// Eight cells and weights; weights are >= 0 and sum to 1.
struct Stencil {
  std::array<std::uint32_t, 8> cell{};  ///< flat cell indices (Grid::index)
  std::array<double, 8> weight{};       ///< trilinear weights [-]
};

/// Precomputed per-axis constants of a grid for fast stencils.
class Interpolator {
 public:
  /// `grid` must have at least one cell per axis and hi > lo.
  explicit Interpolator(const Grid& grid);

  /// Stencil at a point inside the box (the caller has checked it; see check_particles).
  Stencil stencil(const Vec3& p) const;

  /// Interpolates a cell-centred field at p.
  template <typename T>
  T at(const Vec3& p, const T* field) const {
    return at(stencil(p), field);
  }
  /// Interpolates a cell-centred field with a stencil already made (several fields at one
  /// point).
  template <typename T>
  static T at(const Stencil& s, const T* field) {
    T out = field[s.cell[0]] * s.weight[0];
    for (std::size_t c = 1; c < 8; ++c) out += field[s.cell[c]] * s.weight[c];
    return out;
  }

  /// The grid the stencils are for.
  const Grid& grid() const { return grid_; }

 private:
  struct Axis {
    double lo = 0.0;       ///< box lower face [m]
    double inv_h = 1.0;    ///< 1 / cell size [1/m]
    int n = 1;             ///< cells along the axis
  };
  /// Lower cell index and weight of the upper cell along one axis.
  static void axis_weights(const Axis& a, double x, int& i0, int& i1, double& t);

  Grid grid_;
  std::array<Axis, 3> axes_;
};

// Inline: these run once per particle per call on the hot path.
inline void Interpolator::axis_weights(const Axis& a, double x, int& i0, int& i1, double& t) {
  // Coordinate in cell-centre units: cell i's centre is at s = i.
  const double s = (x - a.lo) * a.inv_h - 0.5;
  if (!(s > 0.0)) {  // outer half-cell at the lower wall (or a single cell)
    i0 = 0;
    i1 = 0;
    t = 0.0;
    return;
  }
  if (s >= a.n - 1) {  // outer half-cell at the upper wall
    i0 = a.n - 1;
    i1 = a.n - 1;
    t = 0.0;
    return;
  }
  const double f = std::floor(s);
  i0 = static_cast<int>(f);
  i1 = i0 + 1;
  t = s - f;
}

inline Stencil Interpolator::stencil(const Vec3& p) const {
  int i0, i1, j0, j1, k0, k1;
  double tx, ty, tz;
  axis_weights(axes_[0], p.x, i0, i1, tx);
  axis_weights(axes_[1], p.y, j0, j1, ty);
  axis_weights(axes_[2], p.z, k0, k1, tz);
  const int is[2] = {i0, i1}, js[2] = {j0, j1}, ks[2] = {k0, k1};
  const double wx[2] = {1.0 - tx, tx}, wy[2] = {1.0 - ty, ty}, wz[2] = {1.0 - tz, tz};
  Stencil s;
  int c = 0;
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di, ++c) {
        s.cell[static_cast<std::size_t>(c)] = static_cast<std::uint32_t>(grid_.index(is[di], js[dj], ks[dk]));
        s.weight[static_cast<std::size_t>(c)] = wx[di] * wy[dj] * wz[dk];
      }
  return s;
}

}  // namespace cgc::coupling
