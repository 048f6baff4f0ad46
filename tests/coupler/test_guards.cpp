// The stability guards (app/guards.hpp): each criterion's value against a number computed
// here from its own formula or by integrating the physics, each hard limit just below and
// just above (passes, refused naming the key), the run's watch of every answer, and the
// automatic interval's halving and restoring.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "core/text.hpp"
#include "app/checkpoint.hpp"
#include "app/guards.hpp"
#include "core/error.hpp"
#include "scene_fixture.hpp"

namespace cgc::coupler {
namespace {

using testing::small_scene;
using testing::state_of;

/// `v` with every digit (std::to_string keeps six decimals).
std::string exact(double v) { return exact_text(v); }

/// A scene of resolved 6 mm grains (2500 kg/m^3) on 1 cm cells with inflow `v0`.
Scene bed_scene(double v0, double interval, std::vector<std::string> more = {}) {
  std::vector<std::string> sets{"gas.inflow_velocity=" + exact(v0),
                                "coupling.interval=" + exact(interval),
                                "fluid.cells=[4,8,4]",
                                "dem.gravity=[0,-9.81,0]",
                                "coupling.porosity_scheme=smoothed",
                                "particles.list.0.density=2500",
                                "particles.list.1.density=2500",
                                "particles.list.1.fine_diameter=0.006",
                                "particles.list.2.density=2500"};
  sets.insert(sets.end(), more.begin(), more.end());
  return small_scene(sets);
}

Criterion find(const std::vector<Criterion>& all, const std::string& quantity) {
  for (const Criterion& c : all)
    if (c.quantity.rfind(quantity, 0) == 0) return c;
  throw std::runtime_error("no criterion " + quantity);
}

/// The InputError's text enforce() throws for `c`, or "" when it passes.
std::string refusal(const Criterion& c) {
  try {
    enforce({c});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Guards, GasCflIsRefusedJustAboveOne) {
  // dt (v0 / (eps h_y) + 2 nu (3 / h^2)) on 1 cm cells, nu = 1.8e-5 / 1.2, with eps the bed's
  // porosity: 1 - (the grains' volume) / (box area x height of the top grain).
  const Scene probe = bed_scene(1.0, 1e-3);
  double volume = 0.0, top = 0.0;
  for (const ParticleSpec& p : probe.particles) {
    volume += std::numbers::pi / 6.0 * std::pow(p.diameter, 3);
    top = std::max(top, p.position.y + 0.5 * p.diameter);
  }
  const double eps = 1.0 - volume / (0.04 * 0.04 * top);
  const double rate = 1.0 / (eps * 0.01) + 2.0 * (1.8e-5 / 1.2) * 3.0 / (0.01 * 0.01);
  for (double f : {0.99, 1.01}) {
    const Scene s = bed_scene(1.0, f / rate);
    const Criterion c = find(assess(s, estimate_inputs(s)), "gas CFL");
    EXPECT_NEAR(c.value, f, 1e-9);
    const std::string why = refusal(c);
    if (f < 1.0) {
      EXPECT_EQ(why, "");
    } else {
      EXPECT_NE(why.find("coupling.interval"), std::string::npos) << why;
      EXPECT_NE(why.find("passes at coupling.interval <= "), std::string::npos) << why;
    }
  }
}

TEST(Guards, TheSuggestedIntervalPasses) {
  const Scene s = bed_scene(2.0, 0.02);
  const Criterion c = find(assess(s, estimate_inputs(s)), "gas CFL");
  ASSERT_TRUE(c.refused());
  const std::string at = c.pass.substr(c.pass.find("<= ") + 3);
  const Scene fixed = bed_scene(2.0, std::stod(at));
  EXPECT_FALSE(find(assess(fixed, estimate_inputs(fixed)), "gas CFL").warns());
}

TEST(Guards, TheDemStepCriterionIsTheFractionOfTheContactTimeOfTheLightestPair) {
  // t_c = pi / sqrt(k / m_eff - (C_n / 2 m_eff)^2) for two 6 mm grains of 2500 kg/m^3,
  // with C_n from e = 0.5 (zeta = -ln e / sqrt(pi^2 + ln^2 e)).
  const Scene s = bed_scene(0.5, 1e-3, {"dem.time_step_fraction=0.05"});
  const double m = 2500.0 * std::numbers::pi / 6.0 * 0.006 * 0.006 * 0.006, m_eff = m / 2.0, k = 1e4;
  const double zeta = -std::log(0.5) / std::sqrt(std::numbers::pi * std::numbers::pi + std::log(0.5) * std::log(0.5));
  const double c_n = 2.0 * zeta * std::sqrt(k * m_eff);
  const double t_c = std::numbers::pi / std::sqrt(k / m_eff - std::pow(c_n / (2.0 * m_eff), 2));
  const GuardInputs in = estimate_inputs(s);
  EXPECT_NEAR(in.contact_time, t_c, 1e-12 * t_c);
  const Criterion c = find(assess(s, in), "DEM step / contact time");
  EXPECT_NEAR(c.value, 0.05, 1e-12);
  EXPECT_NEAR(c.limit, 0.118, 0.001);  // docs/STABILITY.md: refused above 0.118 t_c for e = 0.5
  EXPECT_EQ(c.key, "dem.time_step_fraction");
}

TEST(Guards, PeakOverlapMatchesAnIntegratedWallImpactAndIsRefusedAboveAQuarterDiameter) {
  // Integrate m x'' = -k x - C x' (C = 2 zeta sqrt(k m), a wall contact) from x = 0 at the
  // impact speed the criterion names, and take the deepest x.
  const Scene s = bed_scene(3.0, 1e-3, {"dem.stiffness=300"});
  const GuardInputs in = estimate_inputs(s);
  const Criterion c = find(assess(s, in), "peak overlap");
  const double speed = 3.0;  // the inflow, above the start speeds (0) and the fall through the box
  ASSERT_NE(c.basis.find("at 3 m/s"), std::string::npos) << c.basis;
  const double m = 2500.0 * std::numbers::pi / 6.0 * 0.006 * 0.006 * 0.006, k = 300.0;
  const double zeta = -std::log(0.5) / std::sqrt(std::numbers::pi * std::numbers::pi + std::log(0.5) * std::log(0.5));
  const double damp = 2.0 * zeta * std::sqrt(k * m);
  double x = 0.0, v = speed, deepest = 0.0;
  const double h = 1e-8;
  for (int i = 0; i < 10000000 && v > 0.0; ++i) {  // semi-implicit Euler, 1e-8 s steps
    v += h * (-k * x - damp * v) / m;
    x += h * v;
    deepest = std::max(deepest, x);
  }
  EXPECT_NEAR(c.value, deepest / 0.006, 1e-4 * c.value);
  // Soft enough to reach a quarter diameter: refused, naming the stiffness that passes.
  const double k_quarter = k * std::pow(c.value / 0.25, 2);
  for (double f : {1.01, 0.99}) {
    const Scene t = bed_scene(3.0, 1e-3, {"dem.stiffness=" + exact(k_quarter * f)});
    const Criterion o = find(assess(t, estimate_inputs(t)), "peak overlap");
    const std::string why = refusal(o);
    if (f < 1.0) {
      EXPECT_NE(why.find("dem.stiffness"), std::string::npos) << why;
    } else {
      EXPECT_EQ(why, "");
    }
  }
}

TEST(Guards, CouplingIntervalOverTauIsRefusedAboveTwoAndNotWithLinearisedDrag) {
  const Scene s = bed_scene(0.5, 1e-3);
  const Criterion c = find(assess(s, estimate_inputs(s)), "coupling interval / tau_p");
  const double tau = 1e-3 / c.value;
  const Scene over = bed_scene(0.5, 2.01 * tau > 1.0 ? 1.0 : 2.01 * tau);
  if (2.01 * tau <= 1.0) {  // within coupling.interval's range
    const Criterion o = find(assess(over, estimate_inputs(over)), "coupling interval / tau_p");
    EXPECT_TRUE(o.refused());
  }
  // The value scales with the interval: the relaxation the held force applies per step.
  const Scene twice = bed_scene(0.5, 2e-3);
  EXPECT_NEAR(find(assess(twice, estimate_inputs(twice)), "coupling interval / tau_p").value, 2.0 * c.value,
              1e-9 * c.value);
  const Scene lin = bed_scene(0.5, 1e-3, {"coupling.linearised_drag=true"});
  const Criterion l = find(assess(lin, estimate_inputs(lin)), "DEM step / tau_p");
  EXPECT_FALSE(l.interval_bound);
}

TEST(Guards, AWholeGrainInACellIsRefusedUnderTheCentreScheme) {
  // 6 mm grains: 1.13e-7 m^3; a 4 mm cell is 6.4e-8 m^3.
  const Scene s = bed_scene(0.5, 1e-4, {"fluid.cells=[10,20,10]", "coupling.porosity_scheme=centre"});
  const Criterion c = find(assess(s, estimate_inputs(s)), "particle volume / cell volume");
  EXPECT_NEAR(c.value, std::numbers::pi / 6.0 * 0.006 * 0.006 * 0.006 / (0.004 * 0.004 * 0.004), 1e-9);
  EXPECT_NE(refusal(c).find("coupling.porosity_scheme"), std::string::npos);
  const Scene smooth = bed_scene(0.5, 1e-4, {"fluid.cells=[10,20,10]"});
  EXPECT_FALSE(find(assess(smooth, estimate_inputs(smooth)), "particle volume / cell volume").refused());
}

TEST(Guards, PorosityFloorShareOfTheFirstMappingWarnsOnlyOnceKnownAndIsRefusedAboveOnePercent) {
  // 1000 cells of 4 x 8 x 4 mm; the centre scheme.
  const Scene s = bed_scene(0.5, 1e-3, {"fluid.cells=[10,10,10]", "coupling.porosity_scheme=centre",
                                        "coupling.porosity_floor=0.3"});
  GuardInputs in = estimate_inputs(s);  // --check: nothing mapped yet
  for (const Criterion& c : assess(s, in)) EXPECT_EQ(c.quantity.find("porosity floor"), std::string::npos);
  in.floor_hits = 0.0;
  in.floor_lowest = 0.35;
  EXPECT_FALSE(find(assess(s, in), "porosity floor share").warns());
  // 10 of 1000 cells: 1%, at the limit (refused above it): a warning naming the floor at
  // which none would be floored, the lowest porosity (rounded down).
  in.floor_hits = 10.0;
  in.floor_lowest = 0.1234;
  in.floor_passing = 0.31;
  Criterion c = find(assess(s, in), "porosity floor share");
  EXPECT_NEAR(c.value, 0.01, 1e-15);
  EXPECT_TRUE(c.warns());
  EXPECT_FALSE(c.refused());
  EXPECT_EQ(c.pass, "coupling.porosity_floor <= 0.123, or coupling.porosity_scheme: smoothed or divided");
  // 11 cells: refused, naming the floor at which at most 1% would be (rounded down).
  in.floor_hits = 11.0;
  in.floor_passing = 0.18765;
  c = find(assess(s, in), "porosity floor share");
  EXPECT_EQ(refusal(c), "coupling.porosity_floor: porosity floor share at the start is 0.011, above its limit "
                        "0.01; passes at coupling.porosity_floor <= 0.187, or coupling.porosity_scheme: smoothed "
                        "or divided");
  // No floor in (0, 1) passes (the 1% quantile is negative: cells fuller than solid): the scheme.
  in.floor_passing = -0.4;
  in.floor_lowest = -1.7;
  c = find(assess(s, in), "porosity floor share");
  const std::string why = refusal(c);
  EXPECT_EQ(why.rfind("coupling.porosity_scheme: porosity floor share at the start is 0.011", 0), 0u) << why;
  EXPECT_NE(why.find("passes at coupling.porosity_scheme: smoothed or divided"), std::string::npos) << why;
  // A spreading scheme: the floor alone where one passes, else the cells.
  const Scene smooth = bed_scene(0.5, 1e-3, {"fluid.cells=[10,10,10]", "coupling.porosity_floor=0.3"});
  EXPECT_EQ(find(assess(smooth, in), "porosity floor share").key, "fluid.cells");
  in.floor_passing = 0.18765;
  EXPECT_EQ(find(assess(smooth, in), "porosity floor share").pass, "coupling.porosity_floor <= 0.187");
}

TEST(Guards, TheWatchStopsANonFiniteParticleNamingIt) {
  const Scene s = small_scene();
  CouplerState st = state_of(s);
  RunWatch watch(s);
  EXPECT_NO_THROW(watch.check(st, 1, 0.001, 1e-3));
  st.particles.velocity[2].y = std::nan("");
  try {
    watch.check(st, 7, 0.007, 1e-3);
    FAIL() << "no error";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("non-finite particle 2 at coupling step 7 (t = 0.007 s)"), std::string::npos) << m;
  }
}

TEST(Guards, TheWatchStopsAParticleThroughAWallNamingTheWall) {
  const Scene s = small_scene();
  CouplerState st = state_of(s);
  st.particles.position[1].y = -0.001;  // below y = 0
  RunWatch watch(s);
  try {
    watch.check(st, 3, 0.003, 1e-3);
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("particle 1 went through the wall dem.walls.y_min"), std::string::npos)
        << e.what();
  }
  // Without that wall the box is open there: no error (the particle leaves).
  const Scene open = small_scene({"dem.walls.y_min=false"});
  RunWatch open_watch(open);
  EXPECT_NO_THROW(open_watch.check(st, 3, 0.003, 1e-3));
}

TEST(Guards, TheWatchStopsAnOverlapAboveFivePercentNamingTheParticleAndAStiffnessThatPasses) {
  const Scene s = small_scene({"dem.stiffness=1e4"});
  CouplerState st = state_of(s);
  RunWatch watch(s);
  st.particles.max_overlap_ratio = 0.049;  // warns (above 0.02), runs on
  st.particles.max_overlap_particle = 2;
  EXPECT_NO_THROW(watch.check(st, 1, 0.001, 1e-3));
  st.particles.max_overlap_ratio = 0.051;
  try {
    watch.check(st, 2, 0.002, 1e-3);
    FAIL() << "no error";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("the largest contact overlap is 0.051 of a diameter (particle 2) at coupling step 2 "
                      "(t = 0.002 s), above the limit 0.05",
                      0),
              0u)
        << m;
    // The overlap of an impact goes as 1 / sqrt(k): k (0.051 / 0.05)^2 = 10404 N/m passes,
    // rounded up to three digits.
    const std::size_t at = m.find("passes at dem.stiffness >= ");
    ASSERT_NE(at, std::string::npos) << m;
    const double k = std::stod(m.substr(at + 27));
    EXPECT_GE(k, 1e4 * std::pow(0.051 / 0.05, 2)) << m;
    EXPECT_LE(k, 1e4 * std::pow(0.051 / 0.05, 2) * 1.01) << m;
  }
  // The start-up forecast keeps its own levels (a single impact at a conservative speed).
  EXPECT_EQ(kImpactOverlapWarn, 0.05);
  EXPECT_EQ(kImpactOverlapLimit, 0.25);
}

TEST(Guards, TheWatchStopsNonFiniteGas) {
  const Scene s = small_scene();
  CouplerState st = state_of(s);
  RunWatch watch(s);
  st.gas.pressure[3] = std::numeric_limits<double>::infinity();  // i + nx (j + ny k) = 3: cell (1, 1, 0)
  try {
    watch.check(st, 4, 0.004, 1e-3);
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite gas in cell (1, 1, 0)"), std::string::npos) << e.what();
  }
}

// 1000 cells: 9 floored per step (0.9%) runs for ever; at 12 per step (1.2%) the mean of
// the last 10 steps passes 1% on the 4th such step ((6 x 9 + 4 x 12) / 10 = 10.2 cells),
// not before (3rd: 9.9).
TEST(Guards, TheWatchStopsWhenTheFloorActsOnMoreThanOnePercentOfTheCellsOverTenSteps) {
  const Scene s = small_scene({"fluid.cells=[10,10,10]", "coupling.porosity_floor=0.3"});
  CouplerState st = state_of(s);
  RunWatch watch(s);
  st.floor.hits = 9;
  st.floor.lowest = -0.25;
  st.floor.lowest_cell = 123;  // (3, 2, 1)
  std::size_t step = 0;
  auto next = [&](RunWatch& w, CouplerState& state) {
    ++step;
    w.check(state, step, 1e-3 * static_cast<double>(step), 1e-3);
  };
  for (int i = 0; i < 30; ++i) EXPECT_NO_THROW(next(watch, st));
  EXPECT_EQ(st.floor.shares.size(), kFloorWindow);
  st.floor.hits = 12;
  CouplerState saved;  // the state after the 2nd step of 12: a checkpoint's image
  for (int i = 1; i <= 3; ++i) {
    EXPECT_NO_THROW(next(watch, st)) << "step " << i << " of 12";
    if (i == 2) load_state(save_state(st), saved);
  }
  try {
    next(watch, st);
    FAIL() << "no error";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the porosity floor acted on 1.02% of the gas cells (the mean share of the last 10 coupling "
                     "steps), above the limit 1%, at coupling step 34 (t = 0.034 s): the lowest porosity before "
                     "the floor is -0.25 in cell (3, 2, 1), the floor coupling.porosity_floor = 0.3"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("coupling.porosity_scheme: smoothed"), std::string::npos) << m;
  }
  // Resumed from the checkpoint with a fresh watch: it stops at the same step, not before.
  RunWatch resumed(s);
  EXPECT_NO_THROW(resumed.check(saved, 33, 0.033, 1e-3));
  EXPECT_THROW(resumed.check(saved, 34, 0.034, 1e-3), RunError);
}

TEST(Guards, TheWatchMeasuresTheGasCflAndTheParticleTravel) {
  const Scene s = small_scene();  // 2 cm cells
  CouplerState st = state_of(s);
  st.gas.velocity[5] = Vec3{1.0, -2.0, 0.5};
  st.particles.velocity[0] = Vec3{0.0, 3.0, 4.0};
  RunWatch watch(s);
  const Watched w = watch.check(st, 1, 0.002, 2e-3);
  EXPECT_NEAR(w.gas_cfl, 2e-3 * (1.0 + 2.0 + 0.5) / 0.02, 1e-12);
  EXPECT_EQ(w.gas_cell, 5u);
  EXPECT_NEAR(w.travel, 2e-3 * 5.0 / 0.02, 1e-12);
  EXPECT_EQ(w.particle, 0u);
}

TEST(IntervalControl, HalvesAboveTheHighMarkAndRestoresAfterCalmStepsOnAFittingTick) {
  IntervalState s;
  const Tick n_max = 64;  // ticks of the longest interval
  Watched hot;
  hot.gas_cfl = 0.6;
  IntervalControl::update(s, hot, 64, n_max, 1e-5);
  EXPECT_EQ(s.level, 1);
  IntervalControl::update(s, hot, 96, n_max, 1e-5);
  EXPECT_EQ(s.level, 2);  // 16 ticks now
  Watched calm;
  calm.gas_cfl = 0.1;
  Tick t = 112;
  int steps = 0;
  while (s.level == 2) {
    IntervalControl::update(s, calm, t, n_max, 1e-5);
    t += 16;
    ASSERT_LT(++steps, 100);
  }
  EXPECT_GE(steps, IntervalControl::kCalmSteps);
  EXPECT_EQ((t - 16) % 32, 0);  // restored on a tick where the doubled interval fits
  // Between the marks nothing changes, and the level never rises above the start level.
  Watched mid;
  mid.travel = 0.3;
  const int level = s.level;
  for (int i = 0; i < 50; ++i) IntervalControl::update(s, mid, t += 32, n_max, 1e-5);
  EXPECT_EQ(s.level, level);
  s = IntervalState{};
  for (int i = 0; i < 50; ++i) IntervalControl::update(s, calm, 64 * (i + 1), n_max, 1e-5);
  EXPECT_EQ(s.level, 0);
  // Never below the shortest interval.
  for (int i = 0; i < 10; ++i) IntervalControl::update(s, hot, 64 * (i + 1), n_max, 1e-5);
  EXPECT_EQ(s.level, kIntervalLevels);
}

TEST(IntervalControl, StartsAtTheLongestIntervalAtWhichNoIntervalCriterionWarns) {
  // Superficial 2 m/s on 1 cm cells: the interstitial gas CFL passes its warning (0.5) below
  // 2.5 ms; an automatic interval of at most 4 ms starts at the longest 4 ms / 2^k that
  // no interval-bound criterion warns at, and the one twice as long warns.
  const Scene s = bed_scene(2.0, 1e-3, {"coupling.interval=auto", "coupling.max_interval=4e-3"});
  ASSERT_TRUE(s.coupling.adaptive);
  GuardInputs in = estimate_inputs(s);
  const int level = start_level(s, in);
  in.interval = 4e-3 / (1 << level);
  for (const Criterion& c : assess(s, in)) EXPECT_FALSE(c.interval_bound && c.warns()) << c.line();
  in.interval *= 2.0;
  bool warned = false;
  for (const Criterion& c : assess(s, in)) warned = warned || (c.interval_bound && c.warns());
  EXPECT_TRUE(level == 0 || warned);
}

}  // namespace
}  // namespace cgc::coupler
