#include "fluid/multigrid.hpp"

#include <algorithm>
#include <string>

#include "core/error.hpp"
#include "fluid/parallel.hpp"

namespace cgc::fluid {
namespace {

std::size_t flat(const std::array<int, 3>& n, int i, int j, int k) {
  return static_cast<std::size_t>(i) +
         static_cast<std::size_t>(n[0]) *
             (static_cast<std::size_t>(j) +
              static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(k));
}

std::size_t count(const std::array<int, 3>& n) {
  return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) *
         static_cast<std::size_t>(n[2]);
}

}  // namespace

void Multigrid::build(int rows, const int* outer, const int* inner, const double* values) {
  CGC_ASSERT(static_cast<std::size_t>(rows) == count(n_),
             "multigrid: the matrix has " + std::to_string(rows) + " rows, the grid " +
                 std::to_string(count(n_)) + " cells");
  if (levels_.empty() || levels_[0].n != n_) {
    levels_.assign(1, Level{});
    levels_[0].n = n_;
  }
  Level& f = levels_[0];
  const std::size_t nc = count(n_);
  f.diag.assign(nc, 0.0);
  for (auto& w : f.w) w.assign(nc, 0.0);
  const int nx = n_[0], ny = n_[1], nz = n_[2];
#pragma omp parallel for collapse(2) schedule(static) if (worth_threads(count(n_)))
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int c = static_cast<int>(flat(n_, i, j, k));
        for (int p = outer[c]; p < outer[c + 1]; ++p) {
          const int col = inner[p];
          const std::size_t cc = static_cast<std::size_t>(c);
          if (col == c)
            f.diag[cc] = values[p];
          else if (i + 1 < nx && col == c + 1)
            f.w[0][cc] = -values[p];
          else if (j + 1 < ny && col == c + nx)
            f.w[1][cc] = -values[p];
          else if (k + 1 < nz && col == c + nx * ny)
            f.w[2][cc] = -values[p];
        }
      }
  // Coarser levels while they still shrink and are above the exact-solve size.
  std::size_t l = 0;
  while (count(levels_[l].n) > static_cast<std::size_t>(kCoarsestCells)) {
    std::array<int, 3> nn{};
    for (int a = 0; a < 3; ++a) nn[a] = (levels_[l].n[a] + 1) / 2;
    if (nn == levels_[l].n) break;
    if (levels_.size() <= l + 1) levels_.emplace_back();
    levels_[l + 1].n = nn;
    coarsen(levels_[l], levels_[l + 1]);
    ++l;
  }
  levels_.resize(l + 1);
  for (Level& lv : levels_) {
    const auto m = static_cast<Eigen::Index>(count(lv.n));
    lv.x.setZero(m);
    lv.b.setZero(m);
    lv.r.setZero(m);
  }
  // Dense matrix of the coarsest level.
  const Level& c = levels_.back();
  const auto m = static_cast<Eigen::Index>(count(c.n));
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(m, m);
  for (int k = 0; k < c.n[2]; ++k)
    for (int j = 0; j < c.n[1]; ++j)
      for (int i = 0; i < c.n[0]; ++i) {
        const auto r = static_cast<Eigen::Index>(flat(c.n, i, j, k));
        dense(r, r) = c.diag[static_cast<std::size_t>(r)];
        const std::array<int, 3> at{i, j, k};
        for (int a = 0; a < 3; ++a) {
          if (at[a] + 1 >= c.n[a]) continue;
          std::array<int, 3> nb = at;
          ++nb[a];
          const auto s = static_cast<Eigen::Index>(flat(c.n, nb[0], nb[1], nb[2]));
          dense(r, s) = dense(s, r) = -c.w[a][static_cast<std::size_t>(r)];
        }
      }
  coarsest_.compute(dense);
  if (coarsest_.info() != Eigen::Success)
    throw RunError("multigrid: the coarsest pressure matrix is not positive definite");
}

void Multigrid::coarsen(const Level& fine, Level& coarse) const {
  const std::size_t nc = count(coarse.n);
  coarse.diag.assign(nc, 0.0);
  for (auto& w : coarse.w) w.assign(nc, 0.0);
  const double scale = 1.0 / kOvercorrection;
#pragma omp parallel for collapse(2) schedule(static) if (worth_threads(count(coarse.n)))
  for (int K = 0; K < coarse.n[2]; ++K)
    for (int J = 0; J < coarse.n[1]; ++J)
      for (int I = 0; I < coarse.n[0]; ++I) {
        const std::size_t C = flat(coarse.n, I, J, K);
        double diag = 0.0;
        std::array<double, 3> w{0.0, 0.0, 0.0};
        const std::array<int, 3> lo{2 * I, 2 * J, 2 * K};
        for (int k = lo[2]; k < std::min(lo[2] + 2, fine.n[2]); ++k)
          for (int j = lo[1]; j < std::min(lo[1] + 2, fine.n[1]); ++j)
            for (int i = lo[0]; i < std::min(lo[0] + 2, fine.n[0]); ++i) {
              const std::size_t c = flat(fine.n, i, j, k);
              diag += fine.diag[c];
              const std::array<int, 3> at{i, j, k};
              for (int a = 0; a < 3; ++a) {
                const double wc = fine.w[a][c];
                if (wc == 0.0) continue;
                // Inside the aggregate: both off-diagonal entries fold into the diagonal.
                if (at[a] + 1 < lo[a] + 2)
                  diag -= 2.0 * wc;
                else
                  w[a] += wc;
              }
            }
        coarse.diag[C] = diag * scale;
        for (int a = 0; a < 3; ++a) coarse.w[a][C] = w[a] * scale;
      }
}

double Multigrid::add_neighbours(const Level& l, const double* x, std::size_t c, int i, int j, int k, double s) {
  const int nx = l.n[0], ny = l.n[1], nz = l.n[2];
  const std::size_t sy = static_cast<std::size_t>(nx), sz = sy * static_cast<std::size_t>(ny);
  if (i > 0) s += l.w[0][c - 1] * x[c - 1];
  if (i + 1 < nx) s += l.w[0][c] * x[c + 1];
  if (j > 0) s += l.w[1][c - sy] * x[c - sy];
  if (j + 1 < ny) s += l.w[1][c] * x[c + sy];
  if (k > 0) s += l.w[2][c - sz] * x[c - sz];
  if (k + 1 < nz) s += l.w[2][c] * x[c + sz];
  return s;
}

void Multigrid::smooth(const Level& l, int first_colour) const {
  const int nx = l.n[0], ny = l.n[1], nz = l.n[2];
  double* x = l.x.data();
  const double* b = l.b.data();
  for (int pass = 0; pass < 2; ++pass) {
    const int colour = (first_colour + pass) & 1;
#pragma omp parallel for collapse(2) schedule(static) if (worth_threads(count(l.n)))
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = (colour + j + k) & 1; i < nx; i += 2) {
          const std::size_t c = flat(l.n, i, j, k);
          x[c] = add_neighbours(l, x, c, i, j, k, b[c]) / l.diag[c];
        }
  }
}

void Multigrid::residual(const Level& l) const {
  const int nx = l.n[0], ny = l.n[1], nz = l.n[2];
  const double* x = l.x.data();
  const double* b = l.b.data();
  double* r = l.r.data();
#pragma omp parallel for collapse(2) schedule(static) if (worth_threads(count(l.n)))
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t c = flat(l.n, i, j, k);
        r[c] = add_neighbours(l, x, c, i, j, k, b[c] - l.diag[c] * x[c]);
      }
}

void Multigrid::cycle(std::size_t level) const {
  const Level& l = levels_[level];
  if (level + 1 == levels_.size()) {
    l.x = coarsest_.solve(l.b);
    return;
  }
  l.x.setZero();
  for (int s = 0; s < sweeps_; ++s) smooth(l, 0);
  residual(l);
  const Level& c = levels_[level + 1];
  // Restriction: the sum over each aggregate (P^T), children in a fixed order.
#pragma omp parallel for collapse(2) schedule(static) if (worth_threads(count(c.n)))
  for (int K = 0; K < c.n[2]; ++K)
    for (int J = 0; J < c.n[1]; ++J)
      for (int I = 0; I < c.n[0]; ++I) {
        double s = 0.0;
        for (int k = 2 * K; k < std::min(2 * K + 2, l.n[2]); ++k)
          for (int j = 2 * J; j < std::min(2 * J + 2, l.n[1]); ++j)
            for (int i = 2 * I; i < std::min(2 * I + 2, l.n[0]); ++i)
              s += l.r[static_cast<Eigen::Index>(flat(l.n, i, j, k))];
        c.b[static_cast<Eigen::Index>(flat(c.n, I, J, K))] = s;
      }
  cycle(level + 1);
  // Prolongation: piecewise constant.
#pragma omp parallel for collapse(2) schedule(static) if (worth_threads(count(l.n)))
  for (int k = 0; k < l.n[2]; ++k)
    for (int j = 0; j < l.n[1]; ++j)
      for (int i = 0; i < l.n[0]; ++i)
        l.x[static_cast<Eigen::Index>(flat(l.n, i, j, k))] +=
            c.x[static_cast<Eigen::Index>(flat(c.n, i / 2, j / 2, k / 2))];
  for (int s = 0; s < sweeps_; ++s) smooth(l, 1);
}

const Eigen::VectorXd& Multigrid::solve(const Eigen::VectorXd& b) const {
  CGC_ASSERT(!levels_.empty() && b.size() == rows(),
             "multigrid: solve before compute, or wrong size");
  levels_[0].b = b;
  cycle(0);
  return levels_[0].x;
}

}  // namespace cgc::fluid
