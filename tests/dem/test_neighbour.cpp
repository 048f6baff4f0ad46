// The neighbour list against every pair tested directly: the cell grid, its numbering (the
// axis of most cells slowest) and the 13 forward cells must together list each close pair
// once, with i < j in the sorted order, whichever axis of the box is longest.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "dem/neighbour.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

// n particles of radii 1-2 mm scattered in a box of edges `edge` [m].
void scatter(const Vec3& edge, std::size_t n, std::vector<Vec3>& x, std::vector<double>& r) {
  test::Lcg rng{29};
  for (std::size_t i = 0; i < n; ++i) {
    x.push_back(Vec3{(rng.next() + 0.5) * edge.x, (rng.next() + 0.5) * edge.y, (rng.next() + 0.5) * edge.z});
    r.push_back(1.5e-3 + 1.0e-3 * rng.next());
  }
}

class NeighbourList : public ::testing::TestWithParam<int> {};

TEST_P(NeighbourList, ListsEveryPairCloserThanTheCutOffOnceWhicheverAxisIsLongest) {
  // The longest axis is GetParam(): 12 cm against 3 and 4 cm.
  const int longest = GetParam();
  double e[3] = {0.03, 0.04, 0.03};
  e[longest] = 0.12;
  std::vector<Vec3> x0;
  std::vector<double> r0;
  scatter(Vec3{e[0], e[1], e[2]}, 3000, x0, r0);
  const double skin = 0.4e-3, r_max = *std::max_element(r0.begin(), r0.end());
  for (const int threads : {1, 2}) {
    const CellGrid grid = make_grid(x0, 2.0 * r_max + skin, threads);
    EXPECT_EQ(grid.order[2], longest) << "the longest axis is numbered slowest";
    const std::vector<std::uint32_t> order = cell_order(grid, x0, threads);
    std::vector<Vec3> x;
    std::vector<double> r;
    for (const std::uint32_t k : order) {
      x.push_back(x0[k]);
      r.push_back(r0[k]);
    }
    PairList list;
    build_pairs(grid, x, r, skin, threads, false, list);
    std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
    for (std::size_t p = 0; p < list.size(); ++p) {
      const std::uint32_t i = list.first[p], j = list.second[p];
      ASSERT_LT(i, j);
      ASSERT_GE(p, list.row_start[i]);
      ASSERT_LT(p, list.row_start[i + 1]);
      EXPECT_TRUE(listed.insert({i, j}).second) << "pair (" << i << ", " << j << ") listed twice";
    }
    // Every pair within r_i + r_j + skin, tested directly.
    std::size_t close = 0;
    for (std::uint32_t i = 0; i < x.size(); ++i)
      for (std::uint32_t j = i + 1; j < x.size(); ++j) {
        const Vec3 d = x[i] - x[j];
        const double cut = r[i] + r[j] + skin;
        if (dot(d, d) < cut * cut) {
          ++close;
          EXPECT_EQ(listed.count({i, j}), 1u) << "pair (" << i << ", " << j << ") missing";
        }
      }
    EXPECT_EQ(listed.size(), close);
    EXPECT_GT(close, 1000u) << "the scatter is dense enough to test";
  }
}

INSTANTIATE_TEST_SUITE_P(LongestAxis, NeighbourList, ::testing::Values(0, 1, 2));

}  // namespace
}  // namespace cgc::dem
