#pragma once
// Neighbour search: a cell grid (cells no smaller than the list cut-off) and a half
// Verlet list with a skin (Verlet 1967; Allen & Tildesley, "Computer Simulation of
// Liquids", 2nd ed. 2017, §5.3). The solver sorts the particles by cell before building,
// so a cell's particles are contiguous and a pair's partners sit close in memory.
//
// Every build is deterministic and independent of the thread count: work is split into
// fixed blocks whose results are joined in block order.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace cgc::dem {

/// A regular grid of cells over a box. The cells are numbered along the axis of fewest
/// cells fastest and along that of most slowest (order[0], order[1], order[2]: cell c has
/// index c[o0] + n[o0] (c[o1] + n[o1] c[o2])), so that a cell's neighbours across the
/// slowest axis, a layer of cells away in memory, are as near as the box allows, and a
/// split of the particles into consecutive blocks cuts the box across its longest side.
struct CellGrid {
  Vec3 origin;                 ///< lowest corner [m]
  double inv_size[3] = {1.0, 1.0, 1.0};  ///< 1 / cell edge per axis [1/m]
  int n[3] = {1, 1, 1};        ///< cells per axis
  int order[3] = {0, 1, 2};    ///< the axes from fastest to slowest in the numbering

  /// Number of cells.
  std::size_t cells() const {
    return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) *
           static_cast<std::size_t>(n[2]);
  }
  /// Cell coordinate of `x` along `axis` (clamped into the grid).
  int coord(const Vec3& x, int axis) const {
    const double c = (x[axis] - origin[axis]) * inv_size[axis];
    if (!(c > 0.0)) return 0;
    const int i = static_cast<int>(c);
    return i < n[axis] ? i : n[axis] - 1;
  }
  /// Index of the cell of coordinates c (each within the grid).
  std::size_t index(const int c[3]) const {
    const int a = order[0], b = order[1], s = order[2];
    return static_cast<std::size_t>(c[a]) +
           static_cast<std::size_t>(n[a]) *
               (static_cast<std::size_t>(c[b]) + static_cast<std::size_t>(n[b]) * static_cast<std::size_t>(c[s]));
  }
  /// Index of the cell holding `x`.
  std::size_t cell_of(const Vec3& x) const {
    const int c[3] = {coord(x, 0), coord(x, 1), coord(x, 2)};
    return index(c);
  }
};

/// A grid over the bounding box of `x` with cell edges >= `cutoff` [m] and at most
/// about 4 cells per particle (edges grow beyond `cutoff` if the particles spread out).
/// Throws RunError if a position is not finite (a diverged run).
CellGrid make_grid(const std::vector<Vec3>& x, double cutoff, int threads);

/// The stable permutation that sorts particles by cell: `order[new] = old`.
std::vector<std::uint32_t> cell_order(const CellGrid& grid, const std::vector<Vec3>& x,
                                      int threads);

/// A half Verlet list: each pair (i, j), i < j, with |x_i - x_j| < r_i + r_j + skin
/// once, grouped by i; and, when asked for, each particle's pairs as second member (the
/// reverse index, which the solver's sleeping passes read).
struct PairList {
  std::vector<std::uint32_t> first;      ///< i of each pair
  std::vector<std::uint32_t> second;     ///< j of each pair
  std::vector<std::uint32_t> row_start;  ///< pairs with first == i: [row_start[i], row_start[i+1])
  std::vector<std::uint32_t> rev_start;  ///< entries of rev_pair for second == j: [rev_start[j], ..)
  std::vector<std::uint32_t> rev_pair;   ///< pair indices, ascending within each j (both
                                         ///< empty without the reverse index)

  /// Number of pairs.
  std::size_t size() const { return first.size(); }
};

/// Builds `list` for particles already sorted by cell of `grid` (x, r in that order):
/// the grid's cell edges must be >= max(r_i + r_j) + skin. `reverse`: build the reverse
/// index too (else rev_start and rev_pair are left empty).
void build_pairs(const CellGrid& grid, const std::vector<Vec3>& x, const std::vector<double>& r,
                 double skin, int threads, bool reverse, PairList& list);

/// Builds the reverse index of `list` (pairs of n particles) from its pairs.
void build_reverse(std::size_t n, PairList& list);

}  // namespace cgc::dem
