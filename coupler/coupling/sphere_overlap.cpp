#include "coupling/sphere_overlap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.hpp"

namespace cgc::coupling {
namespace {

constexpr double kPi = std::numbers::pi;

// One face coordinate t seen from a disk of radius rho centred at 0: s = sqrt(rho^2 - t^2)
// and a = asin(t / rho); beyond the disk t is clipped to +-rho (s = 0, a = +-pi/2). Computed once per
// face and quadrature point, then shared by every area that face bounds.
struct FaceTerm {
  double t = 0.0, s = 0.0, a = 0.0;
  FaceTerm reflected() const { return FaceTerm{-t, s, -a}; }
};

FaceTerm face_term(double rho, double t) {
  if (t >= rho) return FaceTerm{rho, 0.0, 0.5 * kPi};  // t clipped too (t may be infinite)
  if (t <= -rho) return FaceTerm{-rho, 0.0, -0.5 * kPi};
  return FaceTerm{t, std::sqrt(rho * rho - t * t), std::asin(t / rho)};
}

// Area of the disk with y > t: rho^2 acos(t/rho) - t sqrt(rho^2 - t^2)
// (0 beyond the disk, pi rho^2 below it, through the clipped terms).
double segment_above(double r2, const FaceTerm& f) { return r2 * (0.5 * kPi - f.a) - f.t * f.s; }

// Area of the disk with y > b and z > c for b, c >= 0:
// integral over y in [b, sqrt(rho^2 - c^2)] of (sqrt(rho^2 - y^2) - c), which is
// rho^2/2 (pi/2 - asin(b/rho) - asin(c/rho)) - (b s_b + c s_c)/2 + b c.
double corner_positive(double r2, const FaceTerm& b, const FaceTerm& c) {
  if (b.t * b.t + c.t * c.t >= r2) return 0.0;
  return 0.5 * r2 * (0.5 * kPi - b.a - c.a) - 0.5 * (b.t * b.s + c.t * c.s) + b.t * c.t;
}

// Area of the disk with y > b and z > c, any signs (inclusion-exclusion on reflections).
double corner_above(double r2, const FaceTerm& b, const FaceTerm& c) {
  const bool bp = b.t >= 0.0, cp = c.t >= 0.0;
  if (bp && cp) return corner_positive(r2, b, c);
  if (!bp && cp) return segment_above(r2, c) - corner_positive(r2, b.reflected(), c);
  if (bp) return segment_above(r2, b) - corner_positive(r2, b, c.reflected());
  return kPi * r2 - segment_above(r2, b.reflected()) - segment_above(r2, c.reflected()) +
         corner_positive(r2, b.reflected(), c.reflected());
}

// Area of the disk with y < b and z < c: the reflection of corner_above.
double quadrant_below(double r2, const FaceTerm& b, const FaceTerm& c) {
  return corner_above(r2, b.reflected(), c.reflected());
}

// 6-point Gauss-Legendre on [-1, 1].
constexpr std::array<double, 6> kGaussX = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                           0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
constexpr std::array<double, 6> kGaussW = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                           0.4679139345726910, 0.3607615730481386, 0.1713244923791704};

// Scratch reused by one thread across calls (no allocation once sized).
struct Scratch {
  std::vector<double> breaks;
  std::vector<double> cumulative;  // (ny+1) x (nz+1) corner areas
  std::vector<FaceTerm> terms1, terms2;
};

}  // namespace

double sphere_volume_below(double r, double t) {
  const double tc = std::clamp(t, -r, r);
  const double h = r + tc;
  return kPi * h * h * (2.0 * r - tc) / 3.0;
}

double disk_quadrant_area(double rho, double b, double c) {
  return quadrant_below(rho * rho, face_term(rho, b), face_term(rho, c));
}

namespace {

// Faces of one axis strictly inside (-r, r).
int interior_faces(double r, std::span<const double> f) {
  int n = 0;
  for (double v : f) n += (v > -r && v < r) ? 1 : 0;
  return n;
}

// Index of the cell along an uncut axis that holds the whole sphere extent, or -1 if the
// sphere lies outside the block along that axis.
long holding_cell(double r, std::span<const double> f) {
  for (std::size_t i = 0; i + 1 < f.size(); ++i)
    if (f[i] <= -r && f[i + 1] >= r) return static_cast<long>(i);
  return -1;
}

// General case: integrate along axis 0 (faces f0), areas over axes 1, 2. Cell (i, j, k) of
// the permuted block goes to out[i s0 + j s1 + k s2].
void integrate_block(double r, std::span<const double> f0, std::span<const double> f1,
                     std::span<const double> f2, std::span<double> out, std::size_t s0,
                     std::size_t s1, std::size_t s2) {
  const std::size_t n0 = f0.size() - 1, n1 = f1.size() - 1, n2 = f2.size() - 1;
  thread_local Scratch scratch;
  auto& br = scratch.breaks;
  br.clear();
  const double x_lo = std::max(f0[0], -r), x_hi = std::min(f0[n0], r);
  if (!(x_hi > x_lo)) return;
  const double r2 = r * r;
  auto add_break = [&](double x) {
    if (x > x_lo && x < x_hi) br.push_back(x);
  };
  br.push_back(x_lo);
  br.push_back(x_hi);
  for (std::size_t i = 1; i < n0; ++i) add_break(f0[i]);
  auto add_tangents = [&](std::span<const double> f) {
    for (double y : f)
      if (y * y < r2) {
        const double s = std::sqrt(r2 - y * y);
        add_break(s);
        add_break(-s);
      }
  };
  add_tangents(f1);
  add_tangents(f2);
  for (double y : f1)
    for (double z : f2)
      if (y * y + z * z < r2) {
        const double s = std::sqrt(r2 - y * y - z * z);
        add_break(s);
        add_break(-s);
      }
  std::sort(br.begin(), br.end());

  auto& cum = scratch.cumulative;
  const std::size_t m1 = n1 + 1;
  cum.resize(m1 * (n2 + 1));
  auto& t1 = scratch.terms1;
  auto& t2 = scratch.terms2;
  t1.resize(n1 + 1);
  t2.resize(n2 + 1);
  std::size_t slab = 0;
  for (std::size_t b = 0; b + 1 < br.size(); ++b) {
    const double a0 = br[b], a1 = br[b + 1];
    if (!(a1 > a0)) continue;
    const double mid = 0.5 * (a0 + a1), half = 0.5 * (a1 - a0);
    while (slab + 1 < n0 && f0[slab + 1] <= mid) ++slab;
    for (std::size_t g = 0; g < kGaussX.size(); ++g) {
      const double x = mid + half * kGaussX[g];
      const double rho2 = r2 - x * x;
      if (rho2 <= 0.0) continue;
      const double rho = std::sqrt(rho2);
      const double wgt = half * kGaussW[g];
      for (std::size_t j = 0; j <= n1; ++j) t1[j] = face_term(rho, f1[j]);
      for (std::size_t k = 0; k <= n2; ++k) t2[k] = face_term(rho, f2[k]);
      for (std::size_t k = 0; k <= n2; ++k)
        for (std::size_t j = 0; j <= n1; ++j) cum[j + m1 * k] = quadrant_below(rho2, t1[j], t2[k]);
      for (std::size_t k = 0; k < n2; ++k)
        for (std::size_t j = 0; j < n1; ++j) {
          const double area = cum[(j + 1) + m1 * (k + 1)] - cum[j + m1 * (k + 1)] -
                              cum[(j + 1) + m1 * k] + cum[j + m1 * k];
          out[slab * s0 + j * s1 + k * s2] += wgt * area;
        }
    }
  }
}

}  // namespace

void sphere_block_overlaps(double r, std::span<const double> xf, std::span<const double> yf,
                           std::span<const double> zf, std::span<double> out) {
  CGC_ASSERT(xf.size() >= 2 && yf.size() >= 2 && zf.size() >= 2 &&
                 out.size() == (xf.size() - 1) * (yf.size() - 1) * (zf.size() - 1),
             "sphere_block_overlaps: bad block sizes");
  std::fill(out.begin(), out.end(), 0.0);
  const std::array<std::span<const double>, 3> f = {xf, yf, zf};
  const std::size_t nx = xf.size() - 1, ny = yf.size() - 1;
  const std::array<std::size_t, 3> stride = {1, nx, nx * ny};
  std::array<int, 3> cuts{};
  int cut_axes = 0;
  for (std::size_t a = 0; a < 3; ++a) {
    cuts[a] = interior_faces(r, f[a]);
    cut_axes += cuts[a] > 0 ? 1 : 0;
  }
  if (cut_axes <= 1) {
    // At most one axis cuts the sphere: the other axes each hold it in one cell, and
    // along the cut axis the slab volumes are differences of exact spherical caps.
    std::size_t base = 0;
    std::size_t cut = 3;
    for (std::size_t a = 0; a < 3; ++a) {
      if (cuts[a] > 0) {
        cut = a;
        continue;
      }
      const long c = holding_cell(r, f[a]);
      if (c < 0) return;  // the sphere misses the block
      base += static_cast<std::size_t>(c) * stride[a];
    }
    if (cut == 3) {
      out[base] = 4.0 / 3.0 * kPi * r * r * r;
      return;
    }
    const auto& fc = f[cut];
    for (std::size_t i = 0; i + 1 < fc.size(); ++i)
      out[base + i * stride[cut]] = sphere_volume_below(r, fc[i + 1]) - sphere_volume_below(r, fc[i]);
    return;
  }
  // Integrate along the axis with the most interior faces: the other two then have the
  // fewest corner areas per quadrature point.
  std::size_t a0 = 0;
  for (std::size_t a = 1; a < 3; ++a)
    if (cuts[a] > cuts[a0]) a0 = a;
  const std::size_t a1 = (a0 + 1) % 3, a2 = (a0 + 2) % 3;
  integrate_block(r, f[a0], f[a1], f[a2], out, stride[a0], stride[a1], stride[a2]);
  // The inclusion-exclusion of corner areas can leave -1e-20-sized round-off in cells the
  // sphere barely touches; a volume is never negative.
  for (double& v : out) v = std::max(v, 0.0);
}

}  // namespace cgc::coupling
