// Bit-identical results for 1 and 2 OpenMP threads (DESIGN.md "Deterministic"): every
// floating-point sum runs in a fixed order (chunked_sum.hpp), so the outputs compare equal
// with memcmp, not to a tolerance.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <vector>

#include "common.hpp"
#include "coupling/forces.hpp"
#include "coupling/mapping.hpp"

namespace cgc::coupling {
namespace {

struct Outputs {
  std::vector<double> porosity, beta;
  std::vector<Vec3> solid_velocity, exchange_velocity, force, drag;
  Conservation cons;
};

Outputs run(const char* scheme, int threads) {
  omp_set_num_threads(threads);
  const Grid g = testing::paper_grid();
  const testing::Bed bed = testing::random_bed(g, 30000, 2e-3, 6e-3, 99, 2.0);
  std::vector<Vec3> u(g.cells()), gp(g.cells());
  for (std::size_t c = 0; c < g.cells(); ++c) {
    u[c] = {0.01 * static_cast<double>(c % 7), 1.0 + 0.001 * static_cast<double>(c % 13), 0.0};
    gp[c] = {0.0, -3000.0 - static_cast<double>(c % 5), 0.0};
  }
  Mapper m(g, MappingParams{scheme, 0.0, 0.05}, 6e-3);
  const CellFields& cells = m.map(bed.view());
  ForceModel fm(g, drag_laws().make("di_felice", "f"), GasProps{}, Vec3{0, -9.81, 0});
  const ParticleForces& pf = fm.compute(bed.view(), cells, GasFields{u, gp});
  return Outputs{cells.porosity, fm.last_exchange().beta, cells.solid_velocity,
                 fm.last_exchange().solid_velocity, pf.total, pf.drag, fm.conservation()};
}

template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

TEST(Determinism, OneAndTwoThreadsBitIdentical) {
  const int saved = omp_get_max_threads();
  for (const char* scheme : {"centre", "divided", "smoothed"}) {
    const Outputs a = run(scheme, 1), b = run(scheme, 2);
    EXPECT_TRUE(same_bits(a.porosity, b.porosity)) << scheme;
    EXPECT_TRUE(same_bits(a.solid_velocity, b.solid_velocity)) << scheme;
    EXPECT_TRUE(same_bits(a.beta, b.beta)) << scheme;
    EXPECT_TRUE(same_bits(a.exchange_velocity, b.exchange_velocity)) << scheme;
    EXPECT_TRUE(same_bits(a.force, b.force)) << scheme;
    EXPECT_TRUE(same_bits(a.drag, b.drag)) << scheme;
    EXPECT_EQ(std::memcmp(&a.cons, &b.cons, sizeof(Conservation)), 0) << scheme;
  }
  omp_set_num_threads(saved);
}

}  // namespace
}  // namespace cgc::coupling
