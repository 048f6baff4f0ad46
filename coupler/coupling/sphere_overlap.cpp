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


// ---- Exact closed forms for spheres cut by at most one face per axis ----
//
// With rho(z)^2 = r^2 - z^2, the disk segment area seg(z; t) = rho^2 acos(t/rho) - t sqrt(rho^2 - t^2)
// (t >= 0, |z| < k = sqrt(r^2 - t^2)) has the antiderivative in z (by parts, then partial fractions)
//   Q(z; t) = (r^2 z - z^3/3) acos(t/rho) - t (k^2 + 2 r^2)/3 asin(z/k) - 2/3 t z s
//             + 2/3 r^3 atan(z t / (r s)),   s = sqrt(k^2 - z^2),
// odd in z; Q(k) - Q(-k) is the exact cap volume. The corner area with y > a, z > b
// (a, b >= 0, inside the disk) is seg_a/2 + seg_b/2 - pi rho^2/4 + a b, so the volume of
// the sphere with x > a, y > b, z > c is G(m) - G(max(c, -m)) with
// G(z) = (Q_a(z) + Q_b(z))/2 - pi/4 (r^2 z - z^3/3) + a b z and m = sqrt(r^2 - a^2 - b^2).

// atan2(y, x) for x >= 0, to about 1 ulp: Cephes' atan rational approximation on
// [0, 0.66] after reducing to min/max <= 1 and, above 0.66, by pi/4 + atan((u-1)/(u+1)).
// Several times cheaper than std::atan2, which dominated the closed forms below.
inline double atan2_xpos(double y, double x) {
  constexpr double kPio2 = 1.57079632679489661923, kPio4 = 0.78539816339744830962;
  constexpr double kMoreBits = 6.123233995736765886130e-17;
  const double ay = std::abs(y);
  const bool swap = ay > x;
  const double num = swap ? x : ay, den = swap ? ay : x;
  if (den == 0.0) return 0.0;
  const bool big = num > 0.66 * den;  // then atan(u) = pi/4 + atan((u - 1)/(u + 1))
  const double u = (big ? num - den : num) / (big ? num + den : den);
  const double z = u * u;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
                    1.228866684490136173410e2) * z - 6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z + 4.328810604912902668951e2) * z +
                    4.853903996359136964868e2) * z + 1.945506571482613964425e2;
  double a = (big ? kPio4 : 0.0) + (u * (z * p / q) + u + (big ? 0.5 * kMoreBits : 0.0));
  a = swap ? (kPio2 - a) + kMoreBits : a;
  return y < 0.0 ? -a : a;
}

struct Closed {
  double r, r2, r3;
  // Volume with x > t (t >= 0).
  double cap(double t) const {
    const double h = std::max(r - t, 0.0);
    return kPi * h * h * (2.0 * r + t) / 3.0;
  }
  // G(c) for the pair (a, b) (a, b, c >= 0, c < m). With s_a = sqrt(r^2 - a^2 - c^2),
  // s_b likewise, the two acos terms and the disk term combine into
  // (r^2 c - c^3/3) / 2 * (pi/2 - asin(a/rho) - asin(b/rho)), and the two atan terms into
  // one (tangent addition; both arguments of atan2 stay >= 0 since s_a > b, s_b > a).
  double g(double c, double a, double b) const {
    const double sa = std::sqrt(std::max(r2 - a * a - c * c, 0.0));
    const double sb = std::sqrt(std::max(r2 - b * b - c * c, 0.0));
    const double cross = a * sb + b * sa;
    return 0.5 * (r2 * c - c * c * c / 3.0) * atan2_xpos(sa * sb - a * b, cross) -
           a * (3.0 * r2 - a * a) / 6.0 * atan2_xpos(c, sa) - b * (3.0 * r2 - b * b) / 6.0 * atan2_xpos(c, sb) -
           c * (a * sa + b * sb) / 3.0 + r3 / 3.0 * atan2_xpos(c * r * cross, r2 * sa * sb - c * c * a * b) +
           a * b * c;
  }
  // G(m) for the pair (a, b) (a, b >= 0), half the volume with x > a, y > b. At z = m:
  // s_a = b, s_b = a, acos(a/rho) + acos(b/rho) = pi/2 (the acos terms cancel the disk
  // term exactly), and atan(m a/(r b)) + atan(m b/(r a)) = atan(m r/(a b)) since
  // (m a/(r b)) (m b/(r a)) = m^2/r^2 < 1.
  double wedge_half(double a, double b, double m) const {
    if (!(m > 0.0)) return 0.0;
    return -a * (3.0 * r2 - a * a) / 6.0 * atan2_xpos(m, b) - b * (3.0 * r2 - b * b) / 6.0 * atan2_xpos(m, a) +
           a * b * m / 3.0 + r3 / 3.0 * atan2_xpos(m * r, a * b);
  }
};

// Volumes of the 8 octants of the sphere split by x = a, y = b, z = c (any signs, |.| <= r):
// o[sx + 2 sy + 4 sz], s = 1 on the side above the plane.
void octants(double r, double a, double b, double c, double* o) {
  const Closed cl{r, r * r, r * r * r};
  const bool fx = a < 0.0, fy = b < 0.0, fz = c < 0.0;
  a = std::min(std::abs(a), r);
  b = std::min(std::abs(b), r);
  c = std::min(std::abs(c), r);
  const double v = 4.0 / 3.0 * kPi * cl.r3;
  const double ka = cl.cap(a), kb = cl.cap(b), kc = cl.cap(c);
  const double r2 = cl.r2;
  const double mab2 = r2 - a * a - b * b, mac2 = r2 - a * a - c * c, mbc2 = r2 - b * b - c * c;
  const double mab = mab2 > 0.0 ? std::sqrt(mab2) : 0.0;
  const double mac = mac2 > 0.0 ? std::sqrt(mac2) : 0.0;
  const double mbc = mbc2 > 0.0 ? std::sqrt(mbc2) : 0.0;
  const double gab = cl.wedge_half(a, b, mab);
  const double wab = 2.0 * gab;
  const double wac = 2.0 * cl.wedge_half(a, c, mac);
  const double wbc = 2.0 * cl.wedge_half(b, c, mbc);
  const double t = (c < mab) ? gab - cl.g(c, a, b) : 0.0;
  double u[8];
  u[7] = t;                                            // + + +
  u[3] = wab - t;                                      // + + -
  u[5] = wac - t;                                      // + - +
  u[6] = wbc - t;                                      // - + +
  u[1] = ka - wab - wac + t;                           // + - -
  u[2] = kb - wab - wbc + t;                           // - + -
  u[4] = kc - wac - wbc + t;                           // - - +
  u[0] = v - ka - kb - kc + wab + wac + wbc - t;       // - - -
  const int flip = (fx ? 1 : 0) | (fy ? 2 : 0) | (fz ? 4 : 0);
  for (int i = 0; i < 8; ++i) o[i ^ flip] = std::max(u[i], 0.0);
}

// Along one axis with at most one face inside (-r, r): the plane coordinate (-r if none)
// and the cells below / above it (-1 when outside the block). False if the sphere misses.
bool axis_split(double r, std::span<const double> f, double& t, long& below, long& above) {
  const std::size_t n = f.size() - 1;
  for (std::size_t i = 0; i <= n; ++i)
    if (f[i] > -r && f[i] < r) {
      t = f[i];
      below = i > 0 ? static_cast<long>(i) - 1 : -1;
      above = i < n ? static_cast<long>(i) : -1;
      return true;
    }
  t = -r;
  below = -1;
  above = holding_cell(r, f);
  return above >= 0;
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
  if (cuts[0] <= 1 && cuts[1] <= 1 && cuts[2] <= 1 && cut_axes >= 2) {
    // At most one face per axis inside the sphere: exact octant volumes in closed form.
    double t[3];
    long cell[3][2];
    for (std::size_t a = 0; a < 3; ++a)
      if (!axis_split(r, f[a], t[a], cell[a][0], cell[a][1])) return;
    double o[8];
    octants(r, t[0], t[1], t[2], o);
    for (int i = 0; i < 8; ++i) {
      const long cx = cell[0][i & 1], cy = cell[1][(i >> 1) & 1], cz = cell[2][(i >> 2) & 1];
      if (cx < 0 || cy < 0 || cz < 0) continue;
      out[static_cast<std::size_t>(cx) * stride[0] + static_cast<std::size_t>(cy) * stride[1] +
          static_cast<std::size_t>(cz) * stride[2]] = o[i];
    }
    return;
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

namespace detail {
void sphere_octant_volumes(double r, double a, double b, double c, double* out) { octants(r, a, b, c, out); }
}  // namespace detail

}  // namespace cgc::coupling
