#include "fluid/projection.hpp"

#include <cmath>
#include <vector>

#include "fluid/momentum.hpp"
#include "fluid/parallel.hpp"

namespace cgc::fluid {
namespace {

using Index3 = std::array<int, 3>;

/// Face of family `axis` on side `side` (0 low, 1 high) of cell `c`.
std::size_t face_of(const MacGrid& mg, const Index3& c, std::size_t axis, int side) {
  Index3 f = c;
  f[axis] += side;
  return mg.faces[axis].index(f);
}

}  // namespace

Projection::Projection(const MacGrid& mg, Preconditioner preconditioner, double tolerance,
                       int max_iterations)
    : mg_(mg),
      preconditioner_(preconditioner),
      tolerance_(tolerance),
      max_iterations_(max_iterations) {
  const int nx = mg.n[0], ny = mg.n[1], nz = mg.n[2];
  const auto cells = static_cast<Eigen::Index>(mg.grid.cells());
  const int sy = nx, sz = nx * ny;
  // The pattern, each row's columns in increasing order: -z, -y, -x, centre, +x, +y, +z.
  std::vector<Eigen::Triplet<double, int>> entries;
  entries.reserve(static_cast<std::size_t>(cells) * 7);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int c = static_cast<int>(mg.cell(i, j, k));
        if (k > 0) entries.emplace_back(c, c - sz, 1.0);
        if (j > 0) entries.emplace_back(c, c - sy, 1.0);
        if (i > 0) entries.emplace_back(c, c - 1, 1.0);
        entries.emplace_back(c, c, 1.0);
        if (i + 1 < nx) entries.emplace_back(c, c + 1, 1.0);
        if (j + 1 < ny) entries.emplace_back(c, c + sy, 1.0);
        if (k + 1 < nz) entries.emplace_back(c, c + sz, 1.0);
      }
  matrix_.resize(cells, cells);
  matrix_.setFromTriplets(entries.begin(), entries.end());
  matrix_.makeCompressed();
  rhs_.setZero(cells);
  jacobi_.setTolerance(tolerance);
  jacobi_.setMaxIterations(max_iterations);
  multigrid_.setTolerance(tolerance);
  multigrid_.setMaxIterations(max_iterations);
  multigrid_.preconditioner().set_grid(mg.n);
}

PressureSolve Projection::project(const FaceArrays& uhat, const FaceArrays& a,
                                  const FaceArrays& eps_f, const std::vector<double>& eps_new,
                                  const std::vector<double>& eps_old, double dt, Eigen::VectorXd& p,
                                  FaceArrays& u) {
  const int nx = mg_.n[0], ny = mg_.n[1], nz = mg_.n[2];
  const int* outer = matrix_.outerIndexPtr();
  double* values = matrix_.valuePtr();
  const double volume = mg_.volume;

  // Transmissibility T = A eps^2 / (a h') of a face, h' the distance between the pressure
  // points it joins: h between two centres, h / 2 from a top centre to the outlet face.
  auto transmissibility = [&](std::size_t axis, std::size_t f, double dist) {
    const double e = eps_f[axis][f];
    return mg_.area[axis] * e * e / (a[axis][f] * dist);
  };

#pragma omp parallel for collapse(2) schedule(static) if (worth_threads(mg_.grid.cells()))
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Index3 c{i, j, k};
        const std::size_t ic = mg_.cell(c);
        double b = -volume * (eps_new[ic] - eps_old[ic]) / dt;
        std::array<double, 6> off{};  // -T to the low and high neighbour along x, y, z
        double diag = 0.0;
        for (std::size_t ax = 0; ax < 3; ++ax) {
          for (int side = 0; side < 2; ++side) {
            const std::size_t f = face_of(mg_, c, ax, side);
            const double flux = mg_.area[ax] * eps_f[ax][f] * uhat[ax][f];
            b += side == 0 ? flux : -flux;
            const int nb = c[ax] + (side == 0 ? -1 : 1);
            if (nb >= 0 && nb < mg_.n[ax]) {
              const double t = transmissibility(ax, f, mg_.h[ax]);
              diag += t;
              off[2 * ax + static_cast<std::size_t>(side)] = -t;
            } else if (ax == 1 && side == 1) {
              diag += transmissibility(ax, f, 0.5 * mg_.h[ax]);  // outlet, P = 0
            }
          }
        }
        rhs_[static_cast<Eigen::Index>(ic)] = b;
        // Same order as the pattern.
        int q = outer[ic];
        if (k > 0) values[q++] = off[4];
        if (j > 0) values[q++] = off[2];
        if (i > 0) values[q++] = off[0];
        values[q++] = diag;
        if (i + 1 < nx) values[q++] = off[1];
        if (j + 1 < ny) values[q++] = off[3];
        if (k + 1 < nz) values[q++] = off[5];
      }

  PressureSolve out;
  // GCC 12 reports a null dereference inside Eigen's Ref<const SparseMatrix> (taken by
  // compute()) for the outer index of an empty matrix; the matrix here is never empty.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
  if (preconditioner_ == Preconditioner::jacobi) {
    jacobi_.compute(matrix_);
    p = jacobi_.solveWithGuess(rhs_, p);
    out.iterations = static_cast<int>(jacobi_.iterations());
    out.residual = jacobi_.error();
    out.converged = jacobi_.info() == Eigen::Success;
  } else {
    multigrid_.compute(matrix_);
    p = multigrid_.solveWithGuess(rhs_, p);
    out.iterations = static_cast<int>(multigrid_.iterations());
    out.residual = multigrid_.error();
    out.converged = multigrid_.info() == Eigen::Success;
  }
#pragma GCC diagnostic pop
  out.converged = out.converged && std::isfinite(out.residual) && p.allFinite();

  // Correction of the solved faces; the prescribed ones keep uhat.
  for (std::size_t ax = 0; ax < 3; ++ax) {
    const FaceFamily& fam = mg_.faces[ax];
    u[ax].resize(fam.size());
    const double h = mg_.h[ax];
#pragma omp parallel for collapse(2) schedule(static) if (worth_threads(fam.size()))
    for (int k = 0; k < fam.n[2]; ++k)
      for (int j = 0; j < fam.n[1]; ++j)
        for (int i = 0; i < fam.n[0]; ++i) {
          const Index3 c{i, j, k};
          const std::size_t f = fam.index(c);
          if (!solved_face(mg_, static_cast<int>(ax), c[ax])) {
            u[ax][f] = uhat[ax][f];
            continue;
          }
          Index3 lo = c;
          lo[ax] -= 1;
          const double p_lo = p[static_cast<Eigen::Index>(mg_.cell(lo))];
          double grad;
          if (c[ax] < mg_.n[ax])
            grad = (p[static_cast<Eigen::Index>(mg_.cell(c))] - p_lo) / h;
          else
            grad = (0.0 - p_lo) / (0.5 * h);  // outlet
          u[ax][f] = uhat[ax][f] - eps_f[ax][f] / a[ax][f] * grad;
        }
  }
  return out;
}

}  // namespace cgc::fluid
