#pragma once
// When the fluid kernels use OpenMP threads. Every parallel loop of fluid_core writes each
// output element from exactly one thread and sums nothing across threads, so its result
// is the same for any thread count; this only decides whether threads pay for a loop.
#include <cstddef>

namespace cgc::fluid {

/// Loops over fewer elements than this run on one thread: below it the cost of waking and
/// joining threads (large on a shared, oversubscribed machine) exceeds the work.
inline constexpr std::size_t kParallelMinimum = 16384;

/// True when a loop over `n` elements should use the OpenMP threads.
constexpr bool worth_threads(std::size_t n) {
  return n >= kParallelMinimum;
}

}  // namespace cgc::fluid
