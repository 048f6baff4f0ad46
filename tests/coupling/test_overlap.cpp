// Sphere-cell overlap volumes (sphere_overlap.hpp) against exact special cases and an
// independent brute-force quadrature.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "coupling/sphere_overlap.hpp"

namespace cgc::coupling {
namespace {

constexpr double kPi = std::numbers::pi;

// Independent reference for one cell [x0,x1] x [y0,y1] x [z0,z1] (relative to the centre):
// composite 4-point Gauss over x (400 panels), and for each x an integral over y written
// as y = rho sin(theta) (which removes the square-root end behaviour at the disk edge),
// split where the z-chord's ends cross z0 or z1, 24-point composite Gauss-Legendre (3 x 8)
// per piece; the integrand is the length of [-s, s] n [z0, z1], s = sqrt(rho^2 - y^2).
// Its own error is below about 1e-7 of the sphere volume (the x-integrand keeps (x0 - x)^(3/2) kinks; with 400 panels of 4 points a kinked panel errs by ~ (1/400)^2.5).
double reference_cell(double r, double x0, double x1, double y0, double y1, double z0, double z1) {
  static const double gx4[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  static const double gw4[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  static const double gx8[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                                0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double gw8[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                                0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const double xa = std::max(x0, -r), xb = std::min(x1, r);
  if (!(xb > xa)) return 0.0;
  const int panels = 400;
  double total = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double a = xa + (xb - xa) * p / panels, b = xa + (xb - xa) * (p + 1) / panels;
    for (int g = 0; g < 4; ++g) {
      const double x = 0.5 * (a + b) + 0.5 * (b - a) * gx4[g];
      const double rho2 = r * r - x * x;
      if (rho2 <= 0) continue;
      const double rho = std::sqrt(rho2);
      const double ya = std::max(y0, -rho), yb = std::min(y1, rho);
      if (!(yb > ya)) continue;
      std::vector<double> th = {std::asin(ya / rho), std::asin(yb / rho)};
      for (double z : {z0, z1})
        if (std::abs(z) < rho) {
          const double yc = std::sqrt(rho2 - z * z);
          for (double y : {yc, -yc})
            if (y > ya && y < yb) th.push_back(std::asin(y / rho));
        }
      std::sort(th.begin(), th.end());
      double area = 0.0;
      for (std::size_t i = 0; i + 1 < th.size(); ++i)
        for (int sub = 0; sub < 3; ++sub) {
          const double t0 = th[i] + (th[i + 1] - th[i]) * sub / 3.0, t1 = th[i] + (th[i + 1] - th[i]) * (sub + 1) / 3.0;
          for (int q = 0; q < 8; ++q) {
            const double t = 0.5 * (t0 + t1) + 0.5 * (t1 - t0) * gx8[q];
            const double y = rho * std::sin(t);
            const double s = std::sqrt(std::max(0.0, rho2 - y * y));
            const double len = std::max(0.0, std::min(s, z1) - std::max(-s, z0));
            area += 0.5 * (t1 - t0) * gw8[q] * len * rho * std::cos(t);
          }
        }
      total += 0.5 * (b - a) * gw4[g] * area;
    }
  }
  return total;
}

TEST(SphereOverlap, CapVolumes) {
  const double r = 0.003, v = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_EQ(sphere_volume_below(r, -r), 0.0);
  EXPECT_NEAR(sphere_volume_below(r, r), v, 1e-15 * v);
  EXPECT_NEAR(sphere_volume_below(r, 0.0), 0.5 * v, 1e-15 * v);
  EXPECT_NEAR(sphere_volume_below(r, 2 * r), v, 1e-15 * v);  // clipped
}

TEST(SphereOverlap, DiskQuadrantArea) {
  const double rho = 0.7, full = kPi * rho * rho;
  EXPECT_NEAR(disk_quadrant_area(rho, 0, 0), 0.25 * full, 1e-15);
  EXPECT_NEAR(disk_quadrant_area(rho, HUGE_VAL, HUGE_VAL), full, 1e-15);
  EXPECT_EQ(disk_quadrant_area(rho, -HUGE_VAL, 0.3), 0.0);
  EXPECT_NEAR(disk_quadrant_area(rho, HUGE_VAL, 0.0), 0.5 * full, 1e-15);
  // Symmetry in (b, c) and the four quadrants around any corner adding up to the disk.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const double b = u(rng), c = u(rng);
    EXPECT_NEAR(disk_quadrant_area(rho, b, c), disk_quadrant_area(rho, c, b), 1e-14);
    const double ll = disk_quadrant_area(rho, b, c);
    const double lh = disk_quadrant_area(rho, b, HUGE_VAL) - ll;
    const double hl = disk_quadrant_area(rho, HUGE_VAL, c) - ll;
    const double hh = full - ll - lh - hl;
    EXPECT_GE(hh, -1e-14);
    // Independent: area of {y > b, z > c} by reflection equals the quadrant at (-b, -c).
    EXPECT_NEAR(hh, disk_quadrant_area(rho, -b, -c), 1e-13);
  }
}

// A sphere centred on a cell corner: each of the 8 cells holds exactly 1/8 (the integrand
// is then a polynomial that Gauss-Legendre integrates exactly; round-off only).
TEST(SphereOverlap, CentredOnCornerGivesEighths) {
  const double r = 0.003, v = 4.0 / 3.0 * kPi * r * r * r;
  const std::vector<double> f = {-0.01, 0.0, 0.01};
  std::vector<double> out(8);
  sphere_block_overlaps(r, f, f, f, out);
  for (double o : out) EXPECT_NEAR(o, v / 8, 1e-13 * v);
}

// One cut axis: exact caps.
TEST(SphereOverlap, OneCutAxisIsExactCaps) {
  const double r = 0.003, t = 0.0011;
  const std::vector<double> cut = {-0.01, t, 0.01}, whole = {-0.01, 0.01};
  std::vector<double> out(2);
  sphere_block_overlaps(r, whole, cut, whole, out);
  EXPECT_NEAR(out[0], sphere_volume_below(r, t), 1e-15);
  EXPECT_NEAR(out[0] + out[1], 4.0 / 3.0 * kPi * r * r * r, 1e-15);
}

// General positions, spheres smaller and larger than a cell: every cell against the
// brute-force reference. Tolerance 3e-5 of the sphere volume: the documented quadrature
// error (<= about 2e-5, algebraic end behaviour at tangency points) plus the reference's.
// The block total is exact (the cell areas telescope to the full disk, a polynomial in x).
TEST(SphereOverlap, MatchesBruteForce) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double h = 0.01;
  double worst = 0.0;
  for (int trial = 0; trial < 12; ++trial) {
    const double r = (trial < 8 ? 0.3 + 0.6 * u(rng) : 1.0 + 0.6 * u(rng)) * h;  // d from 0.6 h to 3.2 h
    const double cx = u(rng) * h, cy = u(rng) * h, cz = u(rng) * h;                // centre in cell (0,0,0)
    std::vector<double> f[3];
    const double c[3] = {cx, cy, cz};
    for (int a = 0; a < 3; ++a) {
      const int lo = static_cast<int>(std::floor((c[a] - r) / h)), hi = static_cast<int>(std::floor((c[a] + r) / h));
      for (int i = lo; i <= hi + 1; ++i) f[a].push_back(i * h - c[a]);
    }
    const std::size_t nx = f[0].size() - 1, ny = f[1].size() - 1, nz = f[2].size() - 1;
    std::vector<double> out(nx * ny * nz);
    sphere_block_overlaps(r, f[0], f[1], f[2], out);
    const double v = 4.0 / 3.0 * kPi * r * r * r;
    double total = 0.0;
    for (std::size_t k = 0; k < nz; ++k)
      for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) {
          const double got = out[i + nx * (j + ny * k)];
          total += got;
          const double ref = reference_cell(r, f[0][i], f[0][i + 1], f[1][j], f[1][j + 1], f[2][k], f[2][k + 1]);
          EXPECT_NEAR(got, ref, 3e-5 * v) << "trial " << trial << " cell " << i << j << k;
          worst = std::max(worst, std::abs(got - ref) / v);
        }
    EXPECT_NEAR(total, v, 1e-13 * v) << "trial " << trial;
  }
  std::printf("largest cell error / sphere volume: %.2e\n", worst);
}

// Faces inside the sphere at the block's ends (walls): only the in-block part is counted.
TEST(SphereOverlap, WallsCutTheSphere) {
  const double r = 0.003, w = -0.001;  // wall 1 mm below the centre
  const std::vector<double> x = {w, 0.01}, whole = {-0.01, 0.01};
  std::vector<double> out(1);
  sphere_block_overlaps(r, x, whole, whole, out);
  EXPECT_NEAR(out[0], 4.0 / 3.0 * kPi * r * r * r - sphere_volume_below(r, w), 1e-15);
  // Wall cuts in two axes plus an interior face: the reference again.
  const std::vector<double> y = {-0.002, 0.0015, 0.01}, z = {-0.0025, 0.01};
  std::vector<double> out2(2);
  sphere_block_overlaps(r, x, y, z, out2);
  const double v = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(out2[0], reference_cell(r, w, 0.01, -0.002, 0.0015, -0.0025, 0.01), 3e-5 * v);
  EXPECT_NEAR(out2[1], reference_cell(r, w, 0.01, 0.0015, 0.01, -0.0025, 0.01), 3e-5 * v);
}

}  // namespace
}  // namespace cgc::coupling
