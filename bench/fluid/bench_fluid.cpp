// One fluid step (fluid_core) on the paper's box, 0.1 x 0.3 x 0.1 m, at 10 x 30 x 10,
// 40 x 120 x 40 and 100 x 300 x 100 cells: a bed of eps 0.4 in the lower two thirds with
// beta = 3e4 kg/(m^3 s) (or 1.5e3, the value the Di Felice law gives for the paper's 2 mm
// bed at v0 = 0.5 m/s), solids at rest, v0 = 0.5 m/s, dt = 1e-3 s, convection on.
//
// A coupled run changes the porosity every step, so the bed's porosity carries a ripple
// of amplitude 0.01 travelling at 0.2 m/s: each step's pressure solve has real work (a
// static bed converges in a few iterations from the previous pressure). Before timing,
// 5 steps leave the start-up transient. Counters: cells, pressure iterations per step.
//
//   build-fluid/bench/fluid/bench_fluid [--benchmark_filter=...]
//   OMP_NUM_THREADS sets the threads.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "fluid/model.hpp"

namespace {

using namespace cgc;
using namespace cgc::fluid;

Setup box(int n, Preconditioner pc) {
  Setup s;
  s.grid = Grid{n, 3 * n, n, Vec3{0, 0, 0}, Vec3{0.1, 0.3, 0.1}};
  s.inflow.points = {{0.0, 0.5}};
  s.preconditioner = pc;
  s.max_iterations = 5000;
  return s;
}

void set_bed(const Grid& g, double beta, double t, Exchange& ex) {
  const std::size_t n = g.cells();
  ex.porosity.resize(n);
  ex.beta.resize(n);
  ex.solid_velocity.assign(n, Vec3{});
  const Vec3 h = g.spacing();
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.index(i, j, k);
        const double x = (i + 0.5) * h.x, y = (j + 0.5) * h.y, z = (k + 0.5) * h.z;
        if (y < 0.2) {
          ex.porosity[c] = 0.4 + 0.01 * std::sin(60.0 * (y - 0.2 * t) + 40.0 * x + 30.0 * z);
          ex.beta[c] = beta;
        } else {
          ex.porosity[c] = 1.0;
          ex.beta[c] = 0.0;
        }
      }
}

// Args: cells across (n), beta [kg/(m^3 s)], preconditioner (0 jacobi, 1 multigrid),
// model (0 mac, 1 plug_flow).
void BM_FluidStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double beta = static_cast<double>(state.range(1));
  const Preconditioner pc =
      state.range(2) == 0 ? Preconditioner::jacobi : Preconditioner::multigrid;
  const Setup s = box(n, pc);
  std::unique_ptr<Model> model = make_model(state.range(3) == 0 ? "mac" : "plug_flow", s);
  Exchange ex;
  const double dt = 1e-3;
  double t = 0.0;
  for (int w = 0; w < 5; ++w, t += dt) {
    set_bed(s.grid, beta, t + dt, ex);
    model->advance(t, dt, ex);
  }
  long iterations = 0, steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    set_bed(s.grid, beta, t + dt, ex);
    state.ResumeTiming();
    const StepReport r = model->advance(t, dt, ex);
    benchmark::DoNotOptimize(r);
    iterations += r.iterations;
    ++steps;
    t += dt;
  }
  state.counters["cells"] = static_cast<double>(s.grid.cells());
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(steps);
}

BENCHMARK(BM_FluidStep)
    ->ArgNames({"n", "beta", "mg", "plug"})
    ->Args({10, 30000, 1, 0})
    ->Args({10, 30000, 0, 0})
    ->Args({10, 1500, 1, 0})
    ->Args({10, 30000, 1, 1})
    ->Args({40, 30000, 1, 0})
    ->Args({40, 30000, 0, 0})
    ->Args({40, 1500, 1, 0})
    ->Args({40, 30000, 1, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FluidStep)
    ->ArgNames({"n", "beta", "mg", "plug"})
    // Diagonal scaling is left out at this size: ~1040 iterations and ~30 s a step, 10 min
    // for the case; run it with a custom --benchmark_filter after adding it back if needed.
    ->Args({100, 30000, 1, 0})
    ->Args({100, 1500, 1, 0})
    ->Args({100, 30000, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
