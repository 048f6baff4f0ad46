#include "dem/neighbour.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace cgc::dem {
namespace {

constexpr std::size_t kBlock = 2048;  // particles per work block (fixed: determinism)

std::size_t blocks(std::size_t n) { return (n + kBlock - 1) / kBlock; }

}  // namespace

CellGrid make_grid(const std::vector<Vec3>& x, double cutoff, int threads) {
  const std::size_t n = x.size();
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  double lo0 = lo[0], lo1 = lo[1], lo2 = lo[2], hi0 = hi[0], hi1 = hi[1], hi2 = hi[2];
  bool finite = true;
#pragma omp parallel for num_threads(threads) schedule(static) \
    reduction(min : lo0, lo1, lo2) reduction(max : hi0, hi1, hi2) reduction(&& : finite)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = x[i];
    finite = finite && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
    lo0 = std::min(lo0, p.x); lo1 = std::min(lo1, p.y); lo2 = std::min(lo2, p.z);
    hi0 = std::max(hi0, p.x); hi1 = std::max(hi1, p.y); hi2 = std::max(hi2, p.z);
  }
  if (!finite) throw RunError("DEM: a particle position is not finite (the run diverged)");
  lo[0] = lo0; lo[1] = lo1; lo[2] = lo2; hi[0] = hi0; hi[1] = hi1; hi[2] = hi2;

  CellGrid g;
  if (n == 0) return g;
  // Cells at most ~4 per particle: grow the edge if the box is sparse.
  const double max_cells = 4.0 * static_cast<double>(n) + 64.0;
  double edge = cutoff;
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::max(1.0, std::floor((hi[a] - lo[a]) / edge));
    if (cells <= max_cells) break;
    edge *= 1.25;
  }
  for (int a = 0; a < 3; ++a) {
    const double len = hi[a] - lo[a];
    const int c = static_cast<int>(std::max(1.0, std::floor(len / edge)));
    g.n[a] = c;
    g.origin[a] = lo[a];
    // Edge len / c >= edge; a degenerate axis (all particles in one plane) gets one cell.
    g.inv_size[a] = len > 0.0 ? static_cast<double>(c) / len : 1.0;
  }
  // Fewest cells fastest; ties in axis order (a stable sort of three).
  std::stable_sort(g.order, g.order + 3, [&](int a, int b) { return g.n[a] < g.n[b]; });
  return g;
}

std::vector<std::uint32_t> cell_order(const CellGrid& grid, const std::vector<Vec3>& x,
                                      int threads) {
  const std::size_t n = x.size();
  std::vector<std::uint32_t> key(n);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::size_t i = 0; i < n; ++i) key[i] = static_cast<std::uint32_t>(grid.cell_of(x[i]));
  // Counting sort, stable (serial; O(N + cells)).
  std::vector<std::uint32_t> start(grid.cells() + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++start[key[i] + 1];
  for (std::size_t c = 0; c < grid.cells(); ++c) start[c + 1] += start[c];
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[start[key[i]]++] = static_cast<std::uint32_t>(i);
  return order;
}

void build_pairs(const CellGrid& grid, const std::vector<Vec3>& x, const std::vector<double>& r,
                 double skin, int threads, bool reverse, PairList& list) {
  const std::size_t n = x.size();
  const std::size_t ncell = grid.cells();
  // Cell ranges of the (sorted) particles.
  std::vector<std::uint32_t> cell_start(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start[grid.cell_of(x[i]) + 1];
  for (std::size_t c = 0; c < ncell; ++c) cell_start[c + 1] += cell_start[c];

  // The 13 forward neighbour cells: offsets lexicographically positive from the slowest
  // axis of the numbering to the fastest, in the order of their indices.
  int offsets[13][3];
  int k = 0;
  const int fast = grid.order[0], mid = grid.order[1], slow = grid.order[2];
  for (int ds = -1; ds <= 1; ++ds)
    for (int dm = -1; dm <= 1; ++dm)
      for (int df = -1; df <= 1; ++df)
        if (ds > 0 || (ds == 0 && dm > 0) || (ds == 0 && dm == 0 && df > 0)) {
          offsets[k][fast] = df; offsets[k][mid] = dm; offsets[k][slow] = ds; ++k;
        }

  const std::size_t nb = blocks(n);
  std::vector<std::vector<std::uint32_t>> block_second(nb);
  std::vector<std::uint32_t> count(n, 0);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (std::size_t b = 0; b < nb; ++b) {
    std::vector<std::uint32_t>& out = block_second[b];
    out.reserve(kBlock * 8);
    const std::size_t end = std::min(n, (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) {
      const Vec3 xi = x[i];
      const double ri = r[i] + skin;
      const std::size_t before = out.size();
      const int c[3] = {grid.coord(xi, 0), grid.coord(xi, 1), grid.coord(xi, 2)};
      auto scan = [&](std::size_t from, std::size_t to) {
        for (std::size_t j = from; j < to; ++j) {
          const Vec3 d = xi - x[j];
          const double cut = ri + r[j];
          if (dot(d, d) < cut * cut) out.push_back(static_cast<std::uint32_t>(j));
        }
      };
      const std::size_t own = grid.cell_of(xi);
      scan(i + 1, cell_start[own + 1]);
      for (const auto& o : offsets) {
        const int cn[3] = {c[0] + o[0], c[1] + o[1], c[2] + o[2]};
        if (cn[0] < 0 || cn[1] < 0 || cn[2] < 0 || cn[0] >= grid.n[0] || cn[1] >= grid.n[1] || cn[2] >= grid.n[2])
          continue;
        const std::size_t cell = grid.index(cn);
        scan(cell_start[cell], cell_start[cell + 1]);
      }
      count[i] = static_cast<std::uint32_t>(out.size() - before);
    }
  }

  // Rows, in particle order.
  list.row_start.assign(n + 1, 0);
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    total += count[i];
    list.row_start[i + 1] = static_cast<std::uint32_t>(total);
  }
  CGC_ASSERT(total < std::numeric_limits<std::uint32_t>::max(), "too many neighbour pairs");
  list.first.resize(total);
  list.second.resize(total);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t end = std::min(n, (b + 1) * kBlock);
    std::size_t p = list.row_start[b * kBlock];
    std::copy(block_second[b].begin(), block_second[b].end(), list.second.begin() +
              static_cast<std::ptrdiff_t>(p));
    for (std::size_t i = b * kBlock; i < end; ++i)
      for (std::uint32_t q = list.row_start[i]; q < list.row_start[i + 1]; ++q)
        list.first[q] = static_cast<std::uint32_t>(i);
  }

  if (reverse) {
    build_reverse(n, list);
  } else {
    list.rev_start.clear();
    list.rev_pair.clear();
  }
}

void build_reverse(std::size_t n, PairList& list) {
  // By second member: a counting sort by j, stable, so ascending pair index within each j.
  const std::size_t total = list.size();
  list.rev_start.assign(n + 1, 0);
  for (std::size_t p = 0; p < total; ++p) ++list.rev_start[list.second[p] + 1];
  for (std::size_t i = 0; i < n; ++i) list.rev_start[i + 1] += list.rev_start[i];
  list.rev_pair.resize(total);
  std::vector<std::uint32_t> fill(list.rev_start.begin(), list.rev_start.end() - 1);
  for (std::size_t p = 0; p < total; ++p) list.rev_pair[fill[list.second[p]]++] = static_cast<std::uint32_t>(p);
}

}  // namespace cgc::dem
