// cgc_core's lattice: the points the coupler creates a bed from.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/lattice.hpp"

namespace cgc {
namespace {

LatticeSpec paper_box() {
  LatticeSpec s;
  s.lo = {0, 0, 0};
  s.hi = {0.1, 0.3, 0.1};
  s.spacing = 0.1 / 16;  // 6.25 mm for 6 mm grains
  return s;
}

TEST(Lattice, FillsTheRegionOnCellCentres) {
  const LatticeSpec s = paper_box();
  EXPECT_EQ(lattice_capacity(s), 16u * 48u * 16u);
  const std::vector<Vec3> pts = lattice_positions(s);
  ASSERT_EQ(pts.size(), 16u * 48u * 16u);
  // Cell centres: at least spacing / 2 from every face (to 1e-12 m of round-off).
  for (const Vec3& p : pts)
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(p[a] - s.lo[a], 0.5 * s.spacing - 1e-12);
      EXPECT_GE(s.hi[a] - p[a], 0.5 * s.spacing - 1e-12);
    }
  // Neighbours along x are one spacing apart.
  EXPECT_NEAR(pts[1].x - pts[0].x, s.spacing, 1e-15);
}

TEST(Lattice, TopDownFillPutsTheRequestedPointsHighest) {
  LatticeSpec s = paper_box();
  s.count = 10374;  // the paper's 6 mm bed: 40 full layers of 256 and part of one more
  const std::vector<Vec3> pts = lattice_positions(s);
  ASSERT_EQ(pts.size(), 10374u);
  double lowest = 1.0;
  for (const Vec3& p : pts) lowest = std::min(lowest, p.y);
  // The top layer centre is at 0.3 - spacing / 2; 41 layers down to the lowest.
  EXPECT_NEAR(pts.front().y, 0.3 - 0.5 * s.spacing, 1e-12);
  EXPECT_NEAR(lowest, 0.3 - 0.5 * s.spacing - 40 * s.spacing, 1e-12);
  s.fill = LatticeFill::kBottomUp;
  EXPECT_NEAR(lattice_positions(s).front().y, 0.5 * s.spacing, 1e-12);
}

TEST(Lattice, JitterIsBoundedAndFixedBySeed) {
  LatticeSpec s = paper_box();
  s.jitter = 1e-4;
  s.seed = 5;
  const std::vector<Vec3> plain = lattice_positions(paper_box());
  const std::vector<Vec3> a = lattice_positions(s), b = lattice_positions(s);
  s.seed = 6;
  const std::vector<Vec3> c = lattice_positions(s);
  double largest = 0.0;
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      largest = std::max(largest, std::fabs(a[i][k] - plain[i][k]));
      EXPECT_EQ(a[i][k], b[i][k]);
    }
    differs = differs || a[i].x != c[i].x;
  }
  EXPECT_LE(largest, 1e-4);
  EXPECT_GT(largest, 0.9e-4);  // it does jitter, nearly up to the bound (12288 x 3 draws)
  EXPECT_TRUE(differs);
}

TEST(Lattice, RefusesWhatDoesNotFit) {
  LatticeSpec s = paper_box();
  s.count = 16 * 48 * 16 + 1;
  try {
    lattice_positions(s, "fill");
    FAIL() << "count above capacity accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "fill.count");
    EXPECT_NE(std::string(e.what()).find("12288"), std::string::npos) << e.what();
  }
  s = paper_box();
  s.jitter = 0.5 * s.spacing;
  EXPECT_THROW(lattice_positions(s), InputError);
  s = paper_box();
  s.spacing = 0.0;
  EXPECT_THROW(lattice_positions(s), InputError);
}

}  // namespace
}  // namespace cgc
