#include "coupling/smoothing.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>

#include "core/error.hpp"

namespace cgc::coupling {

Smoother::Axis Smoother::build_axis(int n, double h, double sigma) {
  Axis a;
  a.n = n;
  const auto nn = static_cast<std::size_t>(n);
  a.k.assign(nn * nn, 0.0);
  if (sigma <= 0.0) {
    for (std::size_t i = 0; i < nn; ++i) a.k[i * nn + i] = 1.0;
  } else {
    const double length = n * h;
    const double inv = 1.0 / (sigma * std::numbers::sqrt2);
    // Images farther than ~9 sigma from the box contribute exactly nothing in double.
    const int images = static_cast<int>(std::ceil(9.0 * sigma / (2.0 * length))) + 1;
    for (int j = 0; j < n; ++j) {
      const double xj = (j + 0.5) * h;
      for (int m = -images; m <= images; ++m) {
        for (int side = 0; side < 2; ++side) {
          const double mu = (side == 0 ? xj : -xj) + 2.0 * m * length;
          for (int i = 0; i < n; ++i) {
            const double share =
                0.5 * (std::erf(((i + 1) * h - mu) * inv) - std::erf((i * h - mu) * inv));
            a.k[static_cast<std::size_t>(i) * nn + static_cast<std::size_t>(j)] += share;
          }
        }
      }
      double sum = 0.0;
      for (std::size_t i = 0; i < nn; ++i) sum += a.k[i * nn + static_cast<std::size_t>(j)];
      CGC_ASSERT(sum > 0.0, "smoothing kernel column sums to zero");
      for (std::size_t i = 0; i < nn; ++i) a.k[i * nn + static_cast<std::size_t>(j)] /= sum;
    }
  }
  a.j_lo.assign(nn, 0);
  a.j_hi.assign(nn, 0);
  for (int i = 0; i < n; ++i) {
    int lo = n, hi = 0;
    for (int j = 0; j < n; ++j)
      if (a.k[static_cast<std::size_t>(i) * nn + static_cast<std::size_t>(j)] != 0.0) {
        lo = std::min(lo, j);
        hi = j + 1;
      }
    a.j_lo[static_cast<std::size_t>(i)] = lo < hi ? lo : 0;
    a.j_hi[static_cast<std::size_t>(i)] = hi;
  }
  return a;
}

Smoother::Smoother(const Grid& grid, double sigma) : grid_(grid), sigma_(sigma) {
  CGC_ASSERT(std::isfinite(sigma) && sigma >= 0.0, "smoothing sigma must be finite and >= 0");
  const Vec3 h = grid.spacing();
  axes_[0] = build_axis(grid.nx, h.x, sigma);
  axes_[1] = build_axis(grid.ny, h.y, sigma);
  axes_[2] = build_axis(grid.nz, h.z, sigma);
}

double Smoother::weight(int axis, int i, int j) const {
  const Axis& a = axes_[axis];
  return a.k[static_cast<std::size_t>(i) * static_cast<std::size_t>(a.n) + static_cast<std::size_t>(j)];
}

void Smoother::apply_axis(int axis, const std::vector<double>& in, std::vector<double>& out,
                          std::size_t ncomp) const {
  const Axis& a = axes_[axis];
  const std::size_t n[3] = {static_cast<std::size_t>(grid_.nx), static_cast<std::size_t>(grid_.ny),
                            static_cast<std::size_t>(grid_.nz)};
  const std::size_t stride[3] = {1, n[0], n[0] * n[1]};
  const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
  const auto lines = static_cast<std::int64_t>(n[o1] * n[o2]);
  const std::size_t na = n[axis], sa = stride[axis];
#pragma omp parallel for schedule(static) if (lines * static_cast<std::int64_t>(na) >= 4096)
  for (std::int64_t line = 0; line < lines; ++line) {
    const auto l = static_cast<std::size_t>(line);
    const std::size_t base = (l % n[o1]) * stride[o1] + (l / n[o1]) * stride[o2];
    for (std::size_t i = 0; i < na; ++i) {
      const double* row = &a.k[i * na];
      double* dst = &out[(base + i * sa) * ncomp];
      if (ncomp == 4) {
        // Accumulate in registers (same additions, same order, as the general loop).
        double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
        for (int j = a.j_lo[i]; j < a.j_hi[i]; ++j) {
          const double w = row[j];
          const double* src = &in[(base + static_cast<std::size_t>(j) * sa) * 4];
          s0 += w * src[0];
          s1 += w * src[1];
          s2 += w * src[2];
          s3 += w * src[3];
        }
        dst[0] = s0;
        dst[1] = s1;
        dst[2] = s2;
        dst[3] = s3;
        continue;
      }
      for (std::size_t c = 0; c < ncomp; ++c) dst[c] = 0.0;
      for (int j = a.j_lo[i]; j < a.j_hi[i]; ++j) {
        const double w = row[j];
        const double* src = &in[(base + static_cast<std::size_t>(j) * sa) * ncomp];
        for (std::size_t c = 0; c < ncomp; ++c) dst[c] += w * src[c];
      }
    }
  }
}

void Smoother::apply(std::vector<double>& fields, std::size_t ncomp, std::vector<double>& work) const {
  CGC_ASSERT(fields.size() == grid_.cells() * ncomp, "Smoother::apply: field size does not match the grid");
  if (sigma_ <= 0.0) return;
  work.resize(fields.size());
  apply_axis(0, fields, work, ncomp);
  apply_axis(1, work, fields, ncomp);
  apply_axis(2, fields, work, ncomp);
  fields.swap(work);
}

}  // namespace cgc::coupling
