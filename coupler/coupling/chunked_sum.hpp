#pragma once
// Deterministic parallel scatter-add of per-particle contributions into cell fields.
//
// Particles are split into a fixed number of contiguous chunks (a function of the problem
// size only, never of the thread count); each chunk adds its particles, in index order,
// into its own private copy of the fields; the copies are then summed per cell in chunk
// order. Every floating-point sum therefore happens in the same order whatever the number
// of OpenMP threads, so results are bit-identical for 1, 2 or 16 threads.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace cgc::coupling {

/// Below these sizes a loop runs on one thread: a parallel region costs more than it saves
/// (and the result is the same either way, see above).
inline constexpr std::int64_t kParallelMinParticles = 4096;
inline constexpr std::int64_t kParallelMinValues = 1 << 16;

/// Chunk-private accumulation buffers for `cells` cells of `ncomp` doubles each.
class ChunkedSum {
 public:
  /// Most chunks used (enough for 16 threads).
  static constexpr std::size_t kMaxChunks = 16;

  ChunkedSum(std::size_t cells, std::size_t ncomp) : cells_(cells), ncomp_(ncomp) {
    // Cap the buffers at about 32 MiB in all; the chunk count depends only on the grid.
    const std::size_t per_chunk = std::max<std::size_t>(cells * ncomp, 1);
    chunks_ = std::clamp<std::size_t>((std::size_t{4} << 20) / per_chunk, 1, kMaxChunks);
    data_.assign(chunks_ * cells * ncomp, 0.0);
  }

  /// Number of chunks.
  std::size_t chunks() const { return chunks_; }
  /// Components per cell.
  std::size_t ncomp() const { return ncomp_; }
  /// Particles [first, last) of chunk k when there are n particles.
  std::pair<std::size_t, std::size_t> range(std::size_t k, std::size_t n) const {
    return {n * k / chunks_, n * (k + 1) / chunks_};
  }
  /// Chunk k's buffer: cells x ncomp, packed data[cell * ncomp + c].
  double* chunk(std::size_t k) { return data_.data() + k * cells_ * ncomp_; }

  /// Zeroes every chunk buffer.
  void clear() {
    const auto total = static_cast<std::int64_t>(data_.size());
    double* d = data_.data();
#pragma omp parallel for schedule(static) if (total >= kParallelMinValues)
    for (std::int64_t i = 0; i < total; ++i) d[i] = 0.0;
  }

  /// out[cell * ncomp + c] = sum over chunks, in chunk order. `out` must have the size.
  void reduce(std::vector<double>& out) const {
    const auto n = static_cast<std::int64_t>(cells_ * ncomp_);
    const std::size_t stride = cells_ * ncomp_;
    const double* d = data_.data();
#pragma omp parallel for schedule(static) if (n >= kParallelMinValues)
    for (std::int64_t i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      double s = d[u];
      for (std::size_t k = 1; k < chunks_; ++k) s += d[k * stride + u];
      out[u] = s;
    }
  }

 private:
  std::size_t cells_ = 0, ncomp_ = 0, chunks_ = 1;
  std::vector<double> data_;
};

}  // namespace cgc::coupling
