// DEM kernel benchmarks on settled beds. The paper's 6 mm bed (10,374 grains, 0.1 x 0.3 x
// 0.1 m box, Table 1 parameters) is settled once by the paper's procedure (lattice at the
// top, fall under gravity; cached in the build folder as dem_bed_6mm.txt, delete to
// recompute) and tiled side by side in x and z: 1 x 1, 2 x 4 and 4 x 7 tiles give 10,374,
// 82,992 and 290,472 grains (about the paper's 3 mm and 2 mm bed counts, 85,585 and
// 291,914). Every other tile is mirrored, so a grain that leant on a side wall now
// faces its own mirror image: by symmetry their contact acts as the frictional wall did
// and the tiled bed stays settled (plain translated copies slump at the seams and lose
// 40 % of their contacts in 100 steps). (Scaling the bed
// down to 2 mm instead would leave overlaps 1/scale^2 too large for the lighter grains
// at constant k, and stacking tiles drops them onto a rough surface: both need a long
// re-settle.) The cost per particle-step does not depend on the grain size; the time
// step does (t_c / 20: 1.2e-5 s for 6 mm, 2.3e-6 s for 2 mm).
//
//   bench_dem --benchmark_filter=Step       solver steps, settled and agitated beds, with
//                                           friction and without
//   bench_dem --benchmark_filter=FreeFlight grains away from all contacts
//   bench_dem --benchmark_filter=Neighbour  a full neighbour-list build
//   bench_dem --benchmark_filter=Memory     bytes per grain at up to 10^7 grains
//
// items_per_second is particle-steps per second of wall time (UseRealTime): Google
// Benchmark's default divides by the main thread's CPU time, which leaves out the time it
// sleeps at a barrier waiting for the other threads (OMP_WAIT_POLICY=PASSIVE), and so
// overstated every rate on two threads until 2026-12-17.
#include <benchmark/benchmark.h>

#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include "core/lattice.hpp"
#include "dem/bed.hpp"
#include "dem/neighbour.hpp"
#include "dem/solver.hpp"

namespace cgc::dem {
namespace {

constexpr double kBoxX = 0.1, kBoxY = 0.3, kBoxZ = 0.1;

// The settled 6 mm bed (positions of 10,374 grains of radius 3 mm).
std::vector<Vec3> settled_6mm() {
  const std::string cache = std::string(CGC_BENCH_CACHE_DIR) + "/dem_bed_6mm.txt";
  std::vector<Vec3> x;
  {
    std::ifstream in(cache);
    Vec3 p;
    while (in >> p.x >> p.y >> p.z) x.push_back(p);
    if (x.size() == 10374) return x;
    x.clear();
  }
  std::fprintf(stderr, "settling the 6 mm bed once (cached in %s)...\n", cache.c_str());
  LatticeSpec lattice;
  lattice.hi = {kBoxX, kBoxY, kBoxZ};
  lattice.spacing = kBoxX / 16;
  lattice.count = 10374;
  lattice.jitter = 1e-4;
  lattice.seed = 1;
  std::vector<Particle> ps;
  for (const Vec3& p : lattice_positions(lattice)) ps.push_back({p, {}, {}, 3e-3, 1000.0});
  Params params;
  params.walls.hi = lattice.hi;
  params.dt = default_time_step(params, ps);
  Solver s(params, ps);
  SettleCriteria c;
  c.check_interval = 500;
  settle(s, c);
  x = s.positions();
  std::ofstream out(cache);
  out.precision(17);
  for (const Vec3& p : x) out << p.x << ' ' << p.y << ' ' << p.z << '\n';
  return x;
}

struct Bed {
  Params params;
  std::vector<Particle> particles;
};

// The settled 6 mm bed tiled nx x nz times in x and z (one box height).
Bed tiled(int nx, int nz) {
  const std::vector<Vec3> base = settled_6mm();
  Bed b;
  b.particles.reserve(base.size() * static_cast<std::size_t>(nx * nz));
  for (int i = 0; i < nx; ++i)
    for (int k = 0; k < nz; ++k)
      for (const Vec3& p : base) {
        const double x = i % 2 ? (i + 1) * kBoxX - p.x : i * kBoxX + p.x;
        const double z = k % 2 ? (k + 1) * kBoxZ - p.z : k * kBoxZ + p.z;
        b.particles.push_back({{x, p.y, z}, {}, {}, 3e-3, 1000.0});
      }
  b.params.walls.hi = {nx * kBoxX, kBoxY, nz * kBoxZ};
  b.params.dt = default_time_step(b.params, b.particles);
  return b;
}

// The same, kept for the benchmarks that run on it repeatedly.
const Bed& bed(int nx, int nz) {
  static std::map<int, Bed> beds;
  const int key = 100 * nx + nz;
  auto it = beds.find(key);
  if (it != beds.end()) return it->second;
  return beds.emplace(key, tiled(nx, nz)).first->second;
}

// Bed sizes by index: 10,374, 82,992, 290,472 grains.
const Bed& bed(std::int64_t size) {
  static constexpr int kTiles[3][2] = {{1, 1}, {2, 4}, {4, 7}};
  return bed(kTiles[size][0], kTiles[size][1]);
}

// Deterministic small velocities (rms `speed` per axis) to agitate a bed.
void agitate(std::vector<Particle>& ps, double speed) {
  unsigned long long s = 99;
  auto next = [&] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(s >> 11) * 0x1.0p-53 - 0.5) * std::sqrt(12.0);
  };
  for (Particle& p : ps) p.velocity = {speed * next(), speed * next(), speed * next()};
}

// args: size (0: 10k, 1: 83k, 2: 290k), threads (1, 2), agitated (0: settled, 1: random
// velocities of 0.1 m/s rms per axis, so grains collide and the list is rebuilt often),
// tangential (0: Table 1's friction 0.1, spinning grains; 1: no friction, run by the solver
// without tangential history and torques, and the settled bed slumps; 2: spins frozen,
// dem.rotation = false, run without torques), sleep (1: run.skip.sleep on with its default
// thresholds; on the agitated bed nothing falls asleep in the window, so 1 against 0 is
// what the bookkeeping of sleeping costs where it saves nothing, as in a fluidised bed).
void BM_Step(benchmark::State& state) {
  Bed b = bed(state.range(0));
  b.params.threads = static_cast<int>(state.range(1));
  if (state.range(2)) agitate(b.particles, 0.1);
  if (state.range(3) == 1) b.params.contact.friction = 0.0;
  if (state.range(3) == 2) b.params.rotation = false;
  b.params.sleep.enabled = state.range(4) != 0;
  Solver s(b.params, b.particles);
  s.advance(50);  // warm-up: first rebuilds, page faults
  const std::size_t builds0 = s.neighbour_builds();
  constexpr Tick kSteps = 20;
  for (auto _ : state) s.advance(kSteps);
  state.SetItemsProcessed(state.iterations() * kSteps * static_cast<std::int64_t>(s.size()));
  state.counters["particles"] = static_cast<double>(s.size());
  state.counters["steps_per_build"] =
      static_cast<double>(state.iterations() * kSteps) /
      std::max<double>(1.0, static_cast<double>(s.neighbour_builds() - builds0));
  state.counters["contacts"] = s.diagnostics().mean_contacts;
  state.counters["asleep"] = static_cast<double>(s.sleep_stats().asleep);
}
BENCHMARK(BM_Step)
    ->ArgNames({"size", "threads", "agitated", "tangential", "sleep"})
    ->ArgsProduct({{0, 1, 2}, {1, 2}, {0, 1}, {0}, {0}})
    ->ArgsProduct({{0, 1}, {1, 2}, {0, 1}, {1, 2}, {0}})
    ->ArgsProduct({{0, 1}, {1, 2}, {1}, {0}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

// Free flight: 10,648 grains of 6 mm on a lattice 5 diameters apart (22^3 in a 66 cm box),
// falling under gravity from rest for the whole window, so no two touch. What a grain away
// from all contacts costs a step (integration, its empty row, the rebuilds its fall
// triggers), against the grains of a bed (BM_Step); args: threads, walls (0: none; 1: the
// six walls of a box that no grain reaches in the window, so 1 against 0 is what the tests
// of walls a grain does not touch cost).
void BM_FreeFlight(benchmark::State& state) {
  LatticeSpec lattice;
  lattice.hi = {0.66, 0.66, 0.66};
  lattice.spacing = 0.03;
  std::vector<Particle> ps;
  for (const Vec3& p : lattice_positions(lattice)) ps.push_back({p, {}, {}, 3e-3, 1000.0});
  Params params;
  for (bool& on : params.walls.enabled) on = state.range(1) != 0;
  params.walls.lo = {-0.1, -10.0, -0.1};
  params.walls.hi = {0.76, 0.76, 0.76};
  params.threads = static_cast<int>(state.range(0));
  params.dt = default_time_step(params, ps);
  Solver s(params, ps);
  s.advance(50);
  constexpr Tick kSteps = 20;
  for (auto _ : state) s.advance(kSteps);
  state.SetItemsProcessed(state.iterations() * kSteps * static_cast<std::int64_t>(s.size()));
  state.counters["particles"] = static_cast<double>(s.size());
  state.counters["contacts"] = s.diagnostics().mean_contacts;
}
BENCHMARK(BM_FreeFlight)
    ->ArgNames({"threads", "walls"})
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A full neighbour-list build (grid, sort, pair list) on a bed; args: size, threads.
void BM_NeighbourBuild(benchmark::State& state) {
  const Bed& b = bed(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  std::vector<Vec3> x;
  std::vector<double> r;
  for (const Particle& p : b.particles) {
    x.push_back(p.position);
    r.push_back(p.radius);
  }
  const double skin = 0.2 * r[0];
  const CellGrid grid = make_grid(x, 2.0 * r[0] + skin, threads);
  const std::vector<std::uint32_t> order = cell_order(grid, x, threads);
  std::vector<Vec3> xs(x.size());
  std::vector<double> rs(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    xs[k] = x[order[k]];
    rs[k] = r[order[k]];
  }
  PairList list;
  for (auto _ : state) {
    const CellGrid g = make_grid(xs, 2.0 * rs[0] + skin, threads);
    benchmark::DoNotOptimize(cell_order(g, xs, threads));
    build_pairs(g, xs, rs, skin, threads, false, list);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(x.size()));
  state.counters["pairs_per_particle"] = static_cast<double>(list.size()) / static_cast<double>(x.size());
}
BENCHMARK(BM_NeighbourBuild)
    ->ArgNames({"size", "threads"})
    ->ArgsProduct({{0, 2}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The process's resident memory now [bytes] (Linux /proc/self/statm).
double resident_bytes() {
  std::ifstream in("/proc/self/statm");
  double pages = 0.0, resident = 0.0;
  in >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE));
}

// Bytes allocated now (glibc: the arenas' blocks in use and the blocks mapped on their own).
std::size_t heap_bytes() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

// Memory at scale: the settled bed tiled `tiles` x `tiles` times (31 x 31: 9,969,414
// grains in a 3.1 x 0.3 x 3.1 m box), agitated (0.1 m/s rms per axis) so that the
// neighbour list is rebuilt with its springs carried over, for 100 steps on `threads`.
// Counters, per grain: `resident` the process's resident memory after the steps over what
// it held before the bed was made; `peak` its largest resident memory (getrusage) over the
// same, the bed handed to the solver (88 bytes a grain, freed once the solver holds it) and
// the rebuilds' scratch included; `heap` what the solver holds allocated after the steps.
// Run it alone (--benchmark_filter=Memory): the peak is the whole process's.
void BM_Memory(benchmark::State& state) {
  const int tiles = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const double before = resident_bytes();
    const std::size_t heap0 = heap_bytes();
    Bed b = tiled(tiles, tiles);
    b.params.threads = static_cast<int>(state.range(1));
    agitate(b.particles, 0.1);
    const double n = static_cast<double>(b.particles.size());
    Solver s(b.params, std::move(b.particles));  // the bed is freed once the solver holds it
    s.advance(100);
    const double heap = static_cast<double>(heap_bytes() - heap0);
    rusage use{};
    getrusage(RUSAGE_SELF, &use);
    state.counters["particles"] = n;
    state.counters["builds"] = static_cast<double>(s.neighbour_builds());
    state.counters["resident"] = (resident_bytes() - before) / n;
    state.counters["peak"] = (static_cast<double>(use.ru_maxrss) * 1024.0 - before) / n;
    state.counters["heap"] = heap / n;
  }
}
BENCHMARK(BM_Memory)
    ->ArgNames({"tiles", "threads"})
    ->Args({3, 1})
    ->Args({31, 2})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace cgc::dem

BENCHMARK_MAIN();
