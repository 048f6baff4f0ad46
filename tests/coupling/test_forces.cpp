// Grid to particles: interpolation, momentum balance of the exchange, coarse grain and
// pressure forces.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common.hpp"
#include "coupling/forces.hpp"
#include "coupling/interpolation.hpp"
#include "coupling/mapping.hpp"

namespace cgc::coupling {
namespace {

using testing::Bed;
using testing::paper_grid;
using testing::random_bed;

constexpr double kPi = std::numbers::pi;
const GasProps kAir{1.2, 1.8e-5};

Vec3 cell_centre(const Grid& g, int i, int j, int k) {
  const Vec3 h = g.spacing();
  return {g.lo.x + (i + 0.5) * h.x, g.lo.y + (j + 0.5) * h.y, g.lo.z + (k + 0.5) * h.z};
}

// f(x) = A x + b at the cell centres, on a grid with unequal spacings.
std::vector<Vec3> linear_field(const Grid& g) {
  std::vector<Vec3> f(g.cells());
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const Vec3 x = cell_centre(g, i, j, k);
        f[g.index(i, j, k)] = {0.3 + 2 * x.x - x.y + 5 * x.z, -1 + 7 * x.y, 4 * x.x + 3 * x.z};
      }
  return f;
}

// Inside the hull of the cell centres, trilinear interpolation is exact for linear fields.
// Tolerance 1e-13 absolute on values of order 1: a few dozen operations' round-off.
TEST(Interpolation, LinearFieldsExactInside) {
  const Grid g{7, 9, 5, Vec3{-0.1, 0.2, 0.0}, Vec3{0.25, 0.65, 0.1}};
  const Interpolator ip(g);
  const std::vector<Vec3> f = linear_field(g);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  const Vec3 a = cell_centre(g, 0, 0, 0), b = cell_centre(g, g.nx - 1, g.ny - 1, g.nz - 1);
  for (int t = 0; t < 2000; ++t) {
    const Vec3 p{a.x + u(rng) * (b.x - a.x), a.y + u(rng) * (b.y - a.y), a.z + u(rng) * (b.z - a.z)};
    const Vec3 got = ip.at(p, f.data());
    EXPECT_NEAR(got.x, 0.3 + 2 * p.x - p.y + 5 * p.z, 1e-13);
    EXPECT_NEAR(got.y, -1 + 7 * p.y, 1e-13);
    EXPECT_NEAR(got.z, 4 * p.x + 3 * p.z, 1e-13);
    const Stencil s = ip.stencil(p);
    double wsum = 0;
    for (double w : s.weight) {
      EXPECT_GE(w, 0.0);
      wsum += w;
    }
    EXPECT_NEAR(wsum, 1.0, 1e-15);
  }
}

// In the outer half-cells the value is held constant along the wall normal (the first
// cell's value), linear along the other axes.
TEST(Interpolation, OuterHalfCellsHoldTheWallCell) {
  const Grid g{7, 9, 5, Vec3{-0.1, 0.2, 0.0}, Vec3{0.25, 0.65, 0.1}};
  const Interpolator ip(g);
  const std::vector<Vec3> f = linear_field(g);
  const Vec3 c0 = cell_centre(g, 0, 3, 2), c1 = cell_centre(g, 0, 4, 2);
  const Vec3 p{g.lo.x + 0.1 * (c0.x - g.lo.x), 0.5 * (c0.y + c1.y), c0.z};  // between wall and centre
  const Vec3 got = ip.at(p, f.data());
  const Vec3 held{c0.x, p.y, p.z};
  EXPECT_NEAR(got.x, 0.3 + 2 * held.x - held.y + 5 * held.z, 1e-13);
  EXPECT_NEAR(ip.at(g.lo, f.data()).y, f[0].y, 1e-15);  // box corner: corner cell's value
  EXPECT_NEAR(ip.at(g.hi, f.data()).z, f[g.cells() - 1].z, 1e-15);
}

struct Scene {
  Grid g = paper_grid();
  Bed bed;
  std::vector<Vec3> u, u_new, gradp;
};

Scene random_setup(unsigned seed, double s) {
  Scene st;
  st.bed = random_bed(st.g, 4000, 3e-3, 6e-3, seed, s);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t c = 0; c < st.g.cells(); ++c) {
    st.u.push_back({0.3 * u(rng), 1.5 + u(rng), 0.3 * u(rng)});
    st.u_new.push_back({0.3 * u(rng), 1.5 + u(rng), 0.3 * u(rng)});
    st.gradp.push_back({100 * u(rng), -3000 + 500 * u(rng), 100 * u(rng)});
  }
  return st;
}

// Momentum balance: total drag on the particles = minus the total force on the gas, for
// every law and scheme, resolved and coarse-grained; and in the staggered use (exchange
// with u^n, forces with u^{n+1}, frozen beta). Tolerance 1e-13 relative to
// sum beta (|u| + |v|): round-off of ~4e4 weighted terms.
TEST(Forces, MomentumBalanceToRoundOff) {
  for (double s : {1.0, 3.0})
    for (const char* law_name : {"di_felice", "gidaspow", "beetstra"})
      for (const char* scheme : {"centre", "divided", "smoothed"}) {
        Scene st = random_setup(21, s);
        Mapper m(st.g, MappingParams{scheme, 0.0, 0.05}, 6e-3);
        const CellFields& cells = m.map(st.bed.view());
        ForceModel fm(st.g, drag_laws().make(law_name, "f"), kAir);
        const Exchange& ex = fm.exchange(st.bed.view(), cells, st.u);
        for (const auto* gas_u : {&st.u, &st.u_new}) {
          const ParticleForces& pf = fm.forces(st.bed.view(), GasFields{*gas_u, st.gradp});
          // Independent sums here: particle side and gas side as the gas solver would see it.
          Vec3 fp{}, fg{};
          double scale = 0;
          for (std::size_t i = 0; i < st.bed.x.size(); ++i) {
            fp += pf.drag[i];
            scale += pf.beta[i] * (norm(pf.gas_velocity[i]) + norm(st.bed.v[i]));
          }
          for (std::size_t c = 0; c < st.g.cells(); ++c)
            fg += ex.beta[c] * st.g.cell_volume() * (ex.solid_velocity[c] - (*gas_u)[c]);
          EXPECT_LT(norm(fp + fg) / scale, 1e-13) << law_name << " " << scheme << " s=" << s;
          EXPECT_LT(fm.conservation().momentum_residual, 1e-13);
          EXPECT_NEAR(fm.conservation().particle_drag.y, fp.y, 1e-12 * scale);
          EXPECT_GT(norm(fp), 1e-3 * scale);  // a real, non-cancelling drag
        }
        EXPECT_LT(fm.conservation().volume_residual, 1e-12);
        // Re-evaluating beta at the new slip is not what the gas felt: the diagnostic shows it.
        fm.forces(st.bed.view(), GasFields{st.u_new, st.gradp}, DragUpdate::kReevaluate);
        EXPECT_GT(fm.conservation().momentum_residual, 1e-6) << law_name << " " << scheme;
      }
}

// Drag and linearised form: F_d = beta_i (u_i - v_i) with u_i interpolated, beta_i the
// coarse-grain beta at the interpolated porosity and slip.
// While the gas is held, refresh() gives the particles that moved what exchange() and a
// frozen forces() would give them now, bit for bit (the same operations on the same
// inputs), and leaves every other particle's force as it was.
TEST(Forces, RefreshRecomputesOnlyTheChangedParticles) {
  Scene st = random_setup(31, 1.0);
  Mapper m(st.g, MappingParams{"smoothed", 0.0, 0.05}, 6e-3);
  ForceModel held(st.g, drag_laws().make("di_felice", "f"), kAir, Vec3{0, -9.81, 0});
  ForceModel fresh(st.g, drag_laws().make("di_felice", "f"), kAir, Vec3{0, -9.81, 0});
  held.compute(st.bed.view(), m.map(st.bed.view()), GasFields{st.u, st.gradp});
  const std::vector<Vec3> before = held.last_forces().total;
  std::vector<std::uint32_t> changed;
  for (std::uint32_t i = 7; i < st.bed.x.size(); i += 97) {
    changed.push_back(i);
    st.bed.x[i].y = std::min(st.bed.x[i].y + 0.004, st.g.hi.y - 1e-3);
    st.bed.v[i] = {0.0, 0.0, 0.0};
  }
  const CellFields& cells = m.map(st.bed.view());
  const ParticleForces& a = held.refresh(st.bed.view(), changed, cells, GasFields{st.u, st.gradp});
  const ParticleForces& b = fresh.compute(st.bed.view(), cells, GasFields{st.u, st.gradp});
  std::size_t k = 0;
  for (std::size_t i = 0; i < st.bed.x.size(); ++i) {
    if (k < changed.size() && changed[k] == i) {
      EXPECT_EQ(a.total[i], b.total[i]) << i;
      EXPECT_EQ(a.beta[i], b.beta[i]) << i;
      ++k;
    } else {
      EXPECT_EQ(a.total[i], before[i]) << i;
    }
  }
}

TEST(Forces, DragIsLawAtInterpolatedState) {
  Scene st = random_setup(5, 2.0);
  Mapper m(st.g, MappingParams{"divided", 0.0, 0.05});
  const CellFields& cells = m.map(st.bed.view());
  const DragLaw law = drag_laws().make("di_felice", "f");
  ForceModel fm(st.g, law, kAir);
  const ParticleForces& pf = fm.compute(st.bed.view(), cells, GasFields{st.u, st.gradp});
  const Interpolator ip(st.g);
  for (std::size_t i = 0; i < st.bed.x.size(); i += 97) {
    const Vec3 ui = ip.at(st.bed.x[i], st.u.data());
    const double eps = ip.at(st.bed.x[i], cells.porosity.data());
    const double beta = coarse_beta(law, CoarseGrain{2 * st.bed.r[i], st.bed.df[i]}, eps, norm(ui - st.bed.v[i]), kAir);
    EXPECT_NEAR(pf.beta[i], beta, 1e-12 * beta);
    const Vec3 fd = beta * (ui - st.bed.v[i]);
    EXPECT_NEAR(pf.drag[i].y, fd.y, 1e-12 * norm(fd));
    EXPECT_NEAR(pf.total[i].x, pf.drag[i].x + pf.pressure[i].x, 1e-15);
  }
}

// Coarse grain through the whole pipeline: a 6 mm coarse particle (d_f = 2 mm) and a 2 mm
// fine one at the same place in the same gas (porosity field fixed by hand) get drags in
// the ratio kappa = 27, i.e. the same acceleration.
TEST(Forces, CoarseParticleDragIsKappaTimesFine) {
  const Grid g = paper_grid();
  CellFields cells;
  cells.porosity.assign(g.cells(), 0.45);
  std::vector<Vec3> u(g.cells(), Vec3{0.1, 1.2, 0.0}), gp(g.cells(), Vec3{0, -4000, 0});
  const std::vector<Vec3> x = {{0.043, 0.117, 0.052}}, v = {{0.0, 0.3, 0.1}};
  const std::vector<double> rc = {0.003}, rf = {0.001}, df = {0.002};
  ForceModel fm(g, drag_laws().make("di_felice", "f"), kAir);
  const Vec3 coarse = fm.compute(ParticleSet{x, v, rc, df}, cells, GasFields{u, gp}).drag[0];
  const Vec3 fine = fm.compute(ParticleSet{x, v, rf, {}}, cells, GasFields{u, gp}).drag[0];
  EXPECT_NEAR(coarse.y, 27.0 * fine.y, 1e-13 * std::abs(27.0 * fine.y));
  EXPECT_NEAR(coarse.x, 27.0 * fine.x, 1e-13 * std::abs(27.0 * fine.x));
}

// Pressure force -V_p (grad p + rho_g g), V_p of the simulated particle.
TEST(Forces, PressureGradientForce) {
  const Grid g = paper_grid();
  CellFields cells;
  cells.porosity.assign(g.cells(), 0.4);
  std::vector<Vec3> u(g.cells(), Vec3{}), gp(g.cells(), Vec3{10, -5000, 0});
  const std::vector<Vec3> x = {{0.05, 0.1, 0.05}}, v = {{0, 0, 0}};
  const std::vector<double> r = {0.003}, df = {0.001};
  const double vp = 4.0 / 3.0 * kPi * 27e-9;
  ForceModel full(g, drag_laws().make("gidaspow", "f"), kAir);
  const ParticleForces& a = full.compute(ParticleSet{x, v, r, df}, cells, GasFields{u, gp});
  EXPECT_NEAR(a.pressure[0].y, 5000 * vp, 1e-12 * 5000 * vp);
  EXPECT_NEAR(a.pressure[0].x, -10 * vp, 1e-12 * 10 * vp);
  // Modified pressure: buoyancy rho_g g V_p added back (upward).
  ForceModel modified(g, drag_laws().make("gidaspow", "f"), kAir, Vec3{0, -9.81, 0});
  const ParticleForces& b = modified.compute(ParticleSet{x, v, r, df}, cells, GasFields{u, gp});
  EXPECT_NEAR(b.pressure[0].y, (5000 + 1.2 * 9.81) * vp, 1e-12 * 5000 * vp);
}

// An open domain: particles flagged removed (ParticleSet::removed), parked outside the grid
// as a DEM leaves them, are not mapped, feel no force and are not checked; the others map
// and feel what they would without them (to round-off: their chunked sums differ in order).
TEST(Forces, RemovedParticlesAreMappedOutAndFeelNothing) {
  const Grid g = paper_grid();
  Bed all = random_bed(g, 600, 4e-3, 6e-3, 23, 2.0);  // coarse grains: d_f given
  Bed kept;
  std::vector<std::uint8_t> removed(all.x.size(), 0);
  for (std::size_t i = 0; i < all.x.size(); ++i) {
    if (i % 7 == 3) {
      removed[i] = 1;
      all.x[i].y = g.hi.y + 0.01 + 1e-4 * static_cast<double>(i);  // above the open top
      continue;
    }
    kept.x.push_back(all.x[i]);
    kept.v.push_back(all.v[i]);
    kept.r.push_back(all.r[i]);
    kept.df.push_back(all.df[i]);
  }
  ParticleSet with = all.view();
  with.removed = removed;
  std::vector<Vec3> u(g.cells(), Vec3{0.02, 0.9, -0.01}), gp(g.cells(), Vec3{0, -3000, 0});
  for (const char* scheme : {"centre", "divided", "smoothed"}) {
    Mapper ma(g, MappingParams{scheme, 0.0, 0.01}, 6e-3), mk(g, MappingParams{scheme, 0.0, 0.01}, 6e-3);
    const CellFields& fa = ma.map(with);
    const CellFields& fk = mk.map(kept.view());
    EXPECT_NEAR(fa.particle_volume, kept.volume(), 1e-13 * kept.volume()) << scheme;
    EXPECT_LT(fa.volume_residual, 1e-12) << scheme;
    for (std::size_t c = 0; c < g.cells(); ++c) ASSERT_NEAR(fa.porosity[c], fk.porosity[c], 1e-12) << scheme << " cell " << c;
    ForceModel a(g, drag_laws().make("di_felice", "f"), kAir), k(g, drag_laws().make("di_felice", "f"), kAir);
    const ParticleForces& pa = a.compute(with, fa, GasFields{u, gp});
    const ParticleForces& pk = k.compute(kept.view(), fk, GasFields{u, gp});
    for (std::size_t i = 0, j = 0; i < all.x.size(); ++i) {
      if (removed[i]) {
        EXPECT_EQ(pa.total[i], Vec3{}) << i;
        EXPECT_EQ(pa.beta[i], 0.0) << i;
        continue;
      }
      EXPECT_NEAR(pa.drag[i].y, pk.drag[j].y, 1e-10 * std::abs(pk.drag[j].y)) << scheme << " particle " << i;
      EXPECT_NEAR(pa.pressure[i].y, pk.pressure[j].y, 1e-12 * std::abs(pk.pressure[j].y)) << i;
      ++j;
    }
    for (std::size_t c = 0; c < g.cells(); ++c)
      ASSERT_NEAR(a.last_exchange().beta[c], k.last_exchange().beta[c], 1e-10 * (1.0 + k.last_exchange().beta[c])) << c;
  }
}

}  // namespace
}  // namespace cgc::coupling

namespace cgc::coupling {
namespace {

// No particles: nothing mapped, no exchange, zero residuals, no error.
TEST(Forces, EmptyParticleSet) {
  const Grid g = testing::paper_grid();
  Mapper m(g, MappingParams{"smoothed", 0.01, 0.05});
  const CellFields& cells = m.map(ParticleSet{});
  EXPECT_EQ(cells.particle_volume, 0.0);
  EXPECT_EQ(cells.volume_residual, 0.0);
  std::vector<Vec3> u(g.cells(), Vec3{0, 1, 0}), gp(g.cells());
  ForceModel fm(g, drag_laws().make("gidaspow", "f"), GasProps{});
  EXPECT_TRUE(fm.compute(ParticleSet{}, cells, GasFields{u, gp}).total.empty());
  for (double b : fm.last_exchange().beta) EXPECT_EQ(b, 0.0);
  EXPECT_EQ(fm.conservation().momentum_residual, 0.0);
}

}  // namespace
}  // namespace cgc::coupling
