// Particles to grid: conservation, a lattice of known packing, the floor counter, walls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <numbers>
#include <string>

#include "common.hpp"
#include "core/error.hpp"
#include "coupling/mapping.hpp"

namespace cgc::coupling {
namespace {

using testing::Bed;
using testing::paper_grid;
using testing::random_bed;

constexpr double kPi = std::numbers::pi;
const char* kSchemes[] = {"centre", "divided", "smoothed"};

double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

// Solid volume conserved for random particles (6 mm, 2 mm, and 15-25 mm ones larger than a
// cell), many straddling faces and corners and poking through walls, plus particles placed
// exactly on a face, an edge, a corner and against the walls. Tolerance 1e-12 relative:
// per particle the weights sum to 1 to a few ulps and ~1e5 terms are summed in double
// (error <~ n ulp ~ 1e-11 worst case, ~1e-14 typical).
TEST(Mapping, SolidVolumeConserved) {
  const Grid g = paper_grid();
  for (const char* scheme : kSchemes) {
    for (auto [d0, d1] : {std::pair{6e-3, 6e-3}, std::pair{2e-3, 2e-3}, std::pair{15e-3, 25e-3}}) {
      Bed b = random_bed(g, 3000, d0, d1, 11);
      const double r = 0.5 * d0;
      for (Vec3 p : {Vec3{0.05, 0.1, 0.05}, Vec3{0.05, 0.1, 0.043}, Vec3{0.02, 0.2, 0.03}, Vec3{0, 0, 0},
                     Vec3{0.1, 0.3, 0.1}, Vec3{0.1 - 0.5 * r, 0.15, 0.5 * r}}) {
        b.x.push_back(p);
        b.v.push_back({0, 1, 0});
        b.r.push_back(r);
      }
      Mapper m(g, MappingParams{scheme, 0.0, 0.01}, d1);
      const CellFields& f = m.map(b.view());
      const double v = b.volume();
      EXPECT_NEAR(sum(f.solid_volume), v, 1e-12 * v) << scheme << " d=" << d0;
      EXPECT_NEAR(f.particle_volume, v, 1e-13 * v);
      EXPECT_LT(f.volume_residual, 1e-12);
      for (double s : f.solid_volume) EXPECT_GE(s, 0.0);  // no negative weights, nothing outside
    }
  }
}

// A simple cubic lattice of spheres (d = 0.9 a, spacing a = h/2) with centres on every
// cell face and every cell centre: each interior cell holds 2 sphere-equivalents per axis,
// so its porosity is 1 - 8 (pi/6) d^3 / h^3 exactly. Lengths are powers of two so that
// centres on faces are exact in binary; tolerance 1e-12 (round-off in ~30 weighted sums).
TEST(Mapping, SimpleCubicLatticePorosity) {
  const double h = 1.0 / 128, a = h / 2, d = 0.9 * a;
  const int n = 12;
  const Grid g{n, n, n, Vec3{0, 0, 0}, Vec3{n * h, n * h, n * h}};
  Bed b;
  for (int k = 1; k < 2 * n; ++k)
    for (int j = 1; j < 2 * n; ++j)
      for (int i = 1; i < 2 * n; ++i) {
        b.x.push_back({i * a, j * a, k * a});
        b.v.push_back({0.1, 0.2, 0.3});
        b.r.push_back(0.5 * d);
      }
  const double expected = 1.0 - 8.0 * kPi / 6.0 * d * d * d / (h * h * h);
  for (const char* scheme : kSchemes) {
    // smoothed: sigma = h/2; cells 4 or more from a wall see no wall effect (erfc(5.6) ~ 1e-15).
    Mapper m(g, MappingParams{scheme, h, 0.01}, d);
    const CellFields& f = m.map(b.view());
    const int margin = std::string(scheme) == "smoothed" ? 5 : 1;
    for (int k = margin; k < n - margin; ++k)
      for (int j = margin; j < n - margin; ++j)
        for (int i = margin; i < n - margin; ++i) {
          const std::size_t c = g.index(i, j, k);
          EXPECT_NEAR(f.porosity[c], expected, 1e-12) << scheme << " " << i << j << k;
          EXPECT_NEAR(f.solid_velocity[c].y, 0.2, 1e-14) << scheme;
        }
  }
}

// The floor acts, is counted per call and in total, and leaves solid_volume alone.
TEST(Mapping, FloorIsCounted) {
  const Grid g = paper_grid();
  Bed b;
  for (int i = 0; i < 10; ++i) {  // 10 spheres of 8 mm: solid fraction 2.7 in one cell
    b.x.push_back({0.055, 0.155, 0.055});
    b.v.push_back({0, 0, 0});
    b.r.push_back(0.004);
  }
  Mapper m(g, MappingParams{"centre", 0.0, 0.2});
  const CellFields& f = m.map(b.view());
  const std::size_t c = g.index(5, 15, 5);
  EXPECT_EQ(f.floor_hits, 1u);
  EXPECT_DOUBLE_EQ(f.porosity[c], 0.2);
  EXPECT_NEAR(f.solid_volume[c], b.volume(), 1e-15);
  EXPECT_NEAR(f.min_raw_porosity, 1.0 - b.volume() / g.cell_volume(), 1e-12);
  EXPECT_EQ(f.min_raw_cell, c);
  m.map(b.view());
  EXPECT_EQ(m.floor_hits_total(), 2u);
  // A sparse bed never hits it.
  Mapper sparse(g, MappingParams{"divided", 0.0, 0.2});
  EXPECT_EQ(sparse.map(random_bed(g, 100, 2e-3, 2e-3, 3).view()).floor_hits, 0u);
}

// floor_passing(share) is the largest floor that acts on at most floor(share x cells) cells:
// mapped again with that floor the count is at most that, with the next double above it
// one more (grains of random sizes, so no two cells share a porosity below the empty ones').
TEST(Mapping, FloorPassingIsTheLargestFloorActingOnAtMostTheShare) {
  const Grid g = paper_grid();  // 3000 cells of 1 cm
  const Bed b = random_bed(g, 6000, 3e-3, 6e-3, 17);
  Mapper m(g, MappingParams{"centre", 0.0, 0.01});
  m.map(b.view());
  for (double share : {0.0, 0.001, 0.01, 0.05}) {
    const double at = m.floor_passing(share);
    const auto most = static_cast<std::size_t>(std::floor(share * 3000.0));
    if (!(at > 0.0 && at < 1.0)) {
      ADD_FAILURE() << "share " << share << ": the floor " << at << " is outside (0, 1); choose another bed";
      continue;
    }
    Mapper with(g, MappingParams{"centre", 0.0, at});
    EXPECT_EQ(with.map(b.view()).floor_hits, most) << "share " << share << ", floor " << at;
    Mapper above(g, MappingParams{"centre", 0.0, std::nextafter(at, 1.0)});
    EXPECT_EQ(above.map(b.view()).floor_hits, most + 1) << "share " << share << ", floor " << at;
  }
  EXPECT_EQ(m.floor_passing(0.0), m.last().min_raw_porosity);
}

// Smoothing keeps volume inside the box: one particle in a corner cell, a wide kernel.
TEST(Mapping, SmoothingRespectsWalls) {
  const Grid g = paper_grid();
  Bed b;
  b.x.push_back({0.001, 0.001, 0.001});
  b.v.push_back({0, 0, 0});
  b.r.push_back(0.003);
  Mapper m(g, MappingParams{"smoothed", 0.05, 0.01});
  const CellFields& f = m.map(b.view());
  EXPECT_NEAR(sum(f.solid_volume), b.volume(), 1e-13 * b.volume());
  // Mirror images: the corner cell keeps the largest share, and shares fall off monotonically.
  EXPECT_GT(f.solid_volume[g.index(0, 0, 0)], f.solid_volume[g.index(1, 0, 0)]);
  EXPECT_GT(f.solid_volume[g.index(1, 0, 0)], f.solid_volume[g.index(2, 0, 0)]);
  EXPECT_DOUBLE_EQ(m.smoothing_sigma(), 0.025);
  // The default length: 2.5 diameters, sigma = half of it.
  Mapper dflt(g, MappingParams{"smoothed", 0.0, 0.01}, 0.006);
  EXPECT_DOUBLE_EQ(dflt.smoothing_sigma(), 0.5 * 2.5 * 0.006);
}

TEST(Mapping, BadInputNamesTheField) {
  const Grid g = paper_grid();
  auto field_of = [&](MappingParams p, double d) -> std::string {
    try {
      Mapper m(g, p, d);
    } catch (const InputError& e) {
      return e.field();
    }
    return "";
  };
  EXPECT_EQ(field_of(MappingParams{"gaussian", 0.0, 0.1}, 0.0), "coupling.porosity_scheme");
  EXPECT_EQ(field_of(MappingParams{"divided", 0.0, 0.0}, 0.0), "coupling.porosity_floor");
  EXPECT_EQ(field_of(MappingParams{"divided", 0.0, 1.0}, 0.0), "coupling.porosity_floor");
  EXPECT_EQ(field_of(MappingParams{"smoothed", 0.0, 0.1}, 0.0), "coupling.smoothing_length");
  EXPECT_EQ(recommended_scheme(g, 0.006), "smoothed");
  EXPECT_EQ(recommended_scheme(g, 0.002), "centre");
}

TEST(Mapping, ParticleOutsideTheGridIsAnErrorNamingIt) {
  const Grid g = paper_grid();
  Bed b = random_bed(g, 10, 2e-3, 2e-3, 5);
  b.x[3] = {0.05, 0.30001, 0.05};
  Mapper m(g, MappingParams{"divided", 0.0, 0.1});
  try {
    m.map(b.view());
    FAIL() << "outside particle accepted";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("particle 3 "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside the grid"), std::string::npos) << e.what();
  }
}

// Volume-weighted solid velocity: two particles of volumes 1:8 in one cell.
TEST(Mapping, SolidVelocityIsVolumeWeighted) {
  const Grid g = paper_grid();
  Bed b;
  b.x = {{0.055, 0.155, 0.055}, {0.054, 0.154, 0.056}};
  b.v = {{1, 0, 0}, {0, 1, 0}};
  b.r = {0.001, 0.002};
  Mapper m(g, MappingParams{"centre", 0.0, 0.1});
  const Vec3 us = m.map(b.view()).solid_velocity[g.index(5, 15, 5)];
  EXPECT_NEAR(us.x, 1.0 / 9.0, 1e-15);
  EXPECT_NEAR(us.y, 8.0 / 9.0, 1e-15);
}

}  // namespace
}  // namespace cgc::coupling

namespace cgc::coupling {
namespace {

// Mapper::update after a few particles moved equals a fresh map() of the new state, to
// round-off: the moved ones' old share taken out and the new one put in. Tolerance 1e-12
// of a particle volume per cell (each cell sums ~10 terms and loses a few ulps of the
// cell's solid volume, at most ~1e-7 m^3, when a share is taken out again).
TEST(Mapping, UpdateOfTheMovedParticlesEqualsAFreshMap) {
  const Grid g = testing::paper_grid();
  for (const char* scheme : kSchemes) {
    Bed b = testing::random_bed(g, 3000, 6e-3, 6e-3, 21);
    Mapper incremental(g, MappingParams{scheme, 0.0, 0.01}, 6e-3), fresh(g, MappingParams{scheme, 0.0, 0.01}, 6e-3);
    incremental.map(b.view());
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int round = 0; round < 20; ++round) {
      // 50 particles move by up to a cell and change speed (some stay where they are).
      std::vector<std::uint32_t> moved;
      std::vector<Vec3> from_x, from_v;
      for (std::uint32_t i = static_cast<std::uint32_t>(round); i < 3000; i += 60) {
        moved.push_back(i);
        from_x.push_back(b.x[i]);
        from_v.push_back(b.v[i]);
        for (int a = 0; a < 3; ++a) {
          const double lo = g.lo[a] + 1e-3, hi = g.hi[a] - 1e-3;
          b.x[i][a] = std::clamp(b.x[i][a] + 0.01 * u(rng), lo, hi);
          b.v[i][a] = i % 3 == 0 ? 0.0 : u(rng);
        }
      }
      const CellFields& a = incremental.update(b.view(), moved, from_x, from_v);
      const CellFields& f = fresh.map(b.view());
      const double tol = 1e-12 * 4.0 / 3.0 * kPi * 27e-9;
      for (std::size_t c = 0; c < g.cells(); ++c) {
        ASSERT_NEAR(a.solid_volume[c], f.solid_volume[c], tol) << scheme << " round " << round << " cell " << c;
        ASSERT_NEAR(a.porosity[c], f.porosity[c], tol / g.cell_volume()) << scheme << " cell " << c;
        for (int k = 0; k < 3; ++k)
          ASSERT_NEAR(a.solid_velocity[c][k] * a.solid_volume[c], f.solid_velocity[c][k] * f.solid_volume[c], tol)
              << scheme << " cell " << c;
      }
      EXPECT_EQ(a.floor_hits, f.floor_hits);
    }
  }
}

}  // namespace
}  // namespace cgc::coupling
