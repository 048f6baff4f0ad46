// What one OpenMP hand-over costs on this machine: an empty parallel region (fork and
// join) and a barrier inside one region, on 2 threads. A two-thread DEM step holds two
// regions (kick and drift; the force pass) and one barrier (between the pairs that cross
// into another thread's block and the blocks): two fork/joins and a barrier a step.
// Run under the environment of a run (scripts/run exports OMP_WAIT_POLICY=PASSIVE:
// a waiting thread sleeps, and each hand-over wakes it) and without it (threads spin):
//   OMP_WAIT_POLICY=PASSIVE build/bench/dem/bench_omp_sync
//   build/bench/dem/bench_omp_sync
#include <benchmark/benchmark.h>
#include <omp.h>

namespace {

void BM_ForkJoin(benchmark::State& state) {
  int sink = 0;
  for (auto _ : state) {
#pragma omp parallel num_threads(2) reduction(+ : sink)
    sink += omp_get_thread_num();
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_ForkJoin)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_Barrier(benchmark::State& state) {
  constexpr int kBarriers = 1000;
  for (auto _ : state) {
#pragma omp parallel num_threads(2)
    for (int k = 0; k < kBarriers; ++k) {
#pragma omp barrier
    }
  }
  state.SetItemsProcessed(state.iterations() * kBarriers);  // barriers per second
}
BENCHMARK(BM_Barrier)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
