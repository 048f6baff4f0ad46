#pragma once
// A multigrid preconditioner for Eigen::ConjugateGradient on the 7-point cell-centred
// pressure matrix of a structured grid (the `mac` model's pressure equation).
//
// Structured aggregation: the cells of a level are merged 2 x 2 x 2 (1 along a direction
// with a single cell) into the cells of the next; prolongation is piecewise constant and
// the coarse matrix is the Galerkin product P^T A P divided by `kOvercorrection`: for
// piecewise-constant P that product carries twice the energy of a smooth error, so
// dividing by 2 gives the coarse operator a re-discretisation would give (Braess 1995,
// "Towards algebraic multigrid for elliptic problems of second order", Computing 55, 379;
// Blaheta 1986, "A multilevel method with overcorrection by aggregation", Numer. Math. 49).
// The smoother is red-black Gauss-Seidel, forward before the coarse correction and
// reversed after it, and the coarsest level is solved by a dense Cholesky factor, so one
// V-cycle is a symmetric positive definite operator, as conjugate gradients require.
// Each colour sweep writes every unknown from one thread reading only the other colour,
// and the restriction sums children in a fixed order, so results do not depend on the
// number of OpenMP threads.
#include <array>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace cgc::fluid {

/// One symmetric V-cycle of structured aggregation multigrid, usable as the preconditioner
/// of Eigen::ConjugateGradient (Eigen's preconditioner concept: compute, solve, info).
class Multigrid {
 public:
  using StorageIndex = int;  ///< Eigen's preconditioner concept
  enum { ColsAtCompileTime = Eigen::Dynamic, MaxColsAtCompileTime = Eigen::Dynamic };

  /// Over-correction: the coarse matrix is P^T A P / kOvercorrection (see above).
  static constexpr double kOvercorrection = 2.0;
  /// Levels stop coarsening at or below this many cells; that level is solved exactly.
  static constexpr int kCoarsestCells = 64;

  /// Sets the cell counts (nx, ny, nz) of the grid whose matrix `compute` will get; the
  /// matrix rows are cells in the grid's flat order i + nx (j + ny k).
  void set_grid(const std::array<int, 3>& n) { n_ = n; }
  /// Sweeps of the smoother before and after each coarse correction (default 1).
  void set_sweeps(int sweeps) { sweeps_ = sweeps; }

  /// Eigen's preconditioner concept: nothing depends on the pattern alone.
  template <typename Matrix>
  Multigrid& analyzePattern(const Matrix&) {
    return *this;
  }
  /// Builds the levels from a compressed row-major matrix.
  template <typename Matrix>
  Multigrid& factorize(const Matrix& m) {
    build(static_cast<int>(m.rows()), m.outerIndexPtr(), m.innerIndexPtr(), m.valuePtr());
    return *this;
  }
  /// Same as factorize.
  template <typename Matrix>
  Multigrid& compute(const Matrix& m) {
    return factorize(m);
  }

  /// One V-cycle from a zero guess: an approximation of A^-1 b. The result lives in the
  /// preconditioner until the next call (no allocation per conjugate-gradient iteration).
  const Eigen::VectorXd& solve(const Eigen::VectorXd& b) const;

  /// Always Success once built (a failed coarse factorisation throws RunError).
  Eigen::ComputationInfo info() const { return Eigen::Success; }
  /// Rows of the fine matrix.
  Eigen::Index rows() const {
    return levels_.empty() ? 0 : static_cast<Eigen::Index>(levels_[0].diag.size());
  }
  /// Columns of the fine matrix.
  Eigen::Index cols() const { return rows(); }
  /// Number of levels, the finest included.
  int levels() const { return static_cast<int>(levels_.size()); }

 private:
  struct Level {
    std::array<int, 3> n{};                // cells per direction
    std::vector<double> diag;              // A_cc
    std::array<std::vector<double>, 3> w;  // -A between c and its + neighbour along x, y, z
    mutable Eigen::VectorXd x, b, r;       // work vectors of a V-cycle
  };

  void build(int rows, const int* outer, const int* inner, const double* values);
  void coarsen(const Level& fine, Level& coarse) const;
  /// s plus the off-diagonal part of row c of level l's operator applied to x, the six
  /// neighbours added in a fixed order (x-, x+, y-, y+, z-, z+; absent at the box faces).
  static double add_neighbours(const Level& l, const double* x, std::size_t c, int i, int j, int k, double s);
  void smooth(const Level& l, int first_colour) const;
  void residual(const Level& l) const;
  void cycle(std::size_t level) const;

  std::array<int, 3> n_{1, 1, 1};
  int sweeps_ = 1;
  std::vector<Level> levels_;
  Eigen::LLT<Eigen::MatrixXd> coarsest_;
};

}  // namespace cgc::fluid
