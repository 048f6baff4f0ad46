// Coupling kernels per step: particles-to-grid mapping (each scheme) and the exchange +
// forces, for the paper's beds in the 0.1 x 0.3 x 0.1 m box on 10 x 30 x 10 cells:
// 10,374 x 6 mm, 35,640 x 4 mm and 291,914 x 2 mm particles (PAPER.md Table 2), placed at
// random in the bottom 0.2 m (the bed), random velocities.
//
//   build-coupling/bench/coupling/bench_coupling [--benchmark_filter=...]
//   OMP_NUM_THREADS sets the threads.
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "coupling/forces.hpp"
#include "coupling/mapping.hpp"

namespace {

using namespace cgc;
using namespace cgc::coupling;

struct Bed {
  std::vector<Vec3> x, v;
  std::vector<double> r;
  ParticleSet view() const { return ParticleSet{x, v, r, {}}; }
};

const Grid kGrid{10, 30, 10, Vec3{0, 0, 0}, Vec3{0.1, 0.3, 0.1}};
const int kCounts[] = {10374, 35640, 291914};
const double kDiameters[] = {6e-3, 4e-3, 2e-3};
const char* kSchemes[] = {"centre", "divided", "smoothed"};

const Bed& bed(int which) {
  static std::vector<Bed> beds(3);
  Bed& b = beds[static_cast<std::size_t>(which)];
  if (b.x.empty()) {
    std::mt19937_64 rng(static_cast<unsigned>(which) + 1);
    std::uniform_real_distribution<double> u(0, 1);
    const double d = kDiameters[which];
    for (int i = 0; i < kCounts[which]; ++i) {
      b.x.push_back({0.5 * d + u(rng) * (0.1 - d), 0.5 * d + u(rng) * (0.2 - d), 0.5 * d + u(rng) * (0.1 - d)});
      b.v.push_back({0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5)});
      b.r.push_back(0.5 * d);
    }
  }
  return b;
}

void BM_Map(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const char* scheme = kSchemes[state.range(1)];
  const Bed& b = bed(which);
  Mapper m(kGrid, MappingParams{scheme, 0.0, 0.05}, kDiameters[which]);
  m.map(b.view());  // warm-up (buffers sized)
  for (auto _ : state) benchmark::DoNotOptimize(m.map(b.view()).porosity.data());
  state.SetLabel(std::string(scheme) + " N=" + std::to_string(kCounts[which]));
  state.SetItemsProcessed(state.iterations() * kCounts[which]);
}

void BM_ExchangeAndForces(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const Bed& b = bed(which);
  Mapper m(kGrid, MappingParams{"centre", 0.0, 0.05}, kDiameters[which]);
  const CellFields& cells = m.map(b.view());
  std::vector<Vec3> u(kGrid.cells(), Vec3{0.0, 1.5, 0.0}), gp(kGrid.cells(), Vec3{0, -4000, 0});
  ForceModel fm(kGrid, drag_laws().make("di_felice", "f"), GasProps{}, Vec3{0, -9.81, 0});
  fm.compute(b.view(), cells, GasFields{u, gp});  // warm-up
  for (auto _ : state) {
    fm.exchange(b.view(), cells, u);
    benchmark::DoNotOptimize(fm.forces(b.view(), GasFields{u, gp}).total.data());
  }
  state.SetLabel("di_felice N=" + std::to_string(kCounts[which]));
  state.SetItemsProcessed(state.iterations() * kCounts[which]);
}

void BM_Step(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const char* scheme = kSchemes[state.range(1)];
  const Bed& b = bed(which);
  Mapper m(kGrid, MappingParams{scheme, 0.0, 0.05}, kDiameters[which]);
  std::vector<Vec3> u(kGrid.cells(), Vec3{0.0, 1.5, 0.0}), gp(kGrid.cells(), Vec3{0, -4000, 0});
  ForceModel fm(kGrid, drag_laws().make("di_felice", "f"), GasProps{}, Vec3{0, -9.81, 0});
  fm.compute(b.view(), m.map(b.view()), GasFields{u, gp});  // warm-up
  for (auto _ : state) {
    const CellFields& cells = m.map(b.view());
    fm.exchange(b.view(), cells, u);
    benchmark::DoNotOptimize(fm.forces(b.view(), GasFields{u, gp}).total.data());
  }
  state.SetLabel(std::string(scheme) + " N=" + std::to_string(kCounts[which]));
  state.SetItemsProcessed(state.iterations() * kCounts[which]);
}

// One drag-law evaluation, over a spread of porosities and slips.
void BM_DragLaw(benchmark::State& state) {
  const std::vector<std::string> names = drag_laws().names();
  const std::string& name = names[static_cast<std::size_t>(state.range(0))];
  const DragLaw law = drag_laws().make(name, "f");
  std::vector<DragState> states;
  for (int i = 0; i < 4096; ++i) states.push_back(DragState{4e-3, 0.36 + 0.6 * (i % 97) / 97.0, 0.01 + 0.001 * i});
  const GasProps gas;
  for (auto _ : state) {
    double s = 0;
    for (const DragState& ds : states) s += law.beta_p(ds, gas);
    benchmark::DoNotOptimize(s);
  }
  state.SetLabel(name);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(states.size()));
}

void schemes_and_sizes(benchmark::internal::Benchmark* b) {
  for (int which = 0; which < 3; ++which)
    for (int s = 0; s < 3; ++s) b->Args({which, s});
}

BENCHMARK(BM_Map)->Apply(schemes_and_sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ExchangeAndForces)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Step)->Apply(schemes_and_sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DragLaw)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
