#pragma once
// Reductions whose result does not depend on the thread count: partial sums over fixed
// blocks of indices (computed in parallel), then added in block order.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace cgc::dem {

/// Sum of f(i) for i in [0, n), in a fixed order whatever `threads` is.
template <typename F>
double ordered_sum(std::size_t n, int threads, F&& f) {
  constexpr std::size_t kBlock = 4096;
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  std::vector<double> part(nb, 0.0);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::size_t b = 0; b < nb; ++b) {
    double s = 0.0;
    const std::size_t end = std::min(n, (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) s += f(i);
    part[b] = s;
  }
  double s = 0.0;
  for (double p : part) s += p;
  return s;
}

}  // namespace cgc::dem
