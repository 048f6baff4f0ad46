#pragma once
// Gaussian smoothing of cell fields with walls that reflect (the `smoothed` porosity
// scheme). Separable: one precomputed kernel per axis, applied axis by axis.
//
// Kernel along one axis: the share of cell j's content that lands in cell i when the
// content, placed at cell j's centre, is spread by a Gaussian of standard deviation sigma
// and the parts that would cross the box faces are mirrored back (method of images).
// Each column is normalised to sum 1, so the total of every field is conserved to
// round-off and nothing leaves the box.
#include <cstddef>
#include <vector>

#include "core/grid.hpp"

namespace cgc::coupling {

/// Precomputed separable Gaussian smoother for one grid.
class Smoother {
 public:
  /// sigma [m] is the standard deviation of the Gaussian per axis; 0 means identity.
  Smoother(const Grid& grid, double sigma);

  /// Smooths `fields` in place: ncomp components per cell, packed as
  /// data[cell * ncomp + c] (cell index as Grid::index). `work` is resized to match
  /// (no allocation once it has the size).
  void apply(std::vector<double>& fields, std::size_t ncomp, std::vector<double>& work) const;

  /// Kernel entry K[i][j] of axis a (0 = x, 1 = y, 2 = z): share of cell j's content
  /// that ends in cell i [-].
  double weight(int axis, int i, int j) const;

  /// Standard deviation of the kernel [m].
  double sigma() const { return sigma_; }

 private:
  struct Axis {
    int n = 1;
    std::vector<double> k;   ///< n x n, row-major K[i * n + j]
    std::vector<int> j_lo;   ///< first nonzero column of row i
    std::vector<int> j_hi;   ///< one past the last nonzero column of row i
  };
  static Axis build_axis(int n, double h, double sigma);
  void apply_axis(int axis, const std::vector<double>& in, std::vector<double>& out,
                  std::size_t ncomp) const;

  Grid grid_;
  double sigma_ = 0.0;
  Axis axes_[3];
};

}  // namespace cgc::coupling
