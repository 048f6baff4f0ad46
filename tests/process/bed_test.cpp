// The paper's 6 mm fluidised bed through the three real processes (PAPER.md §4): the
// settled bed of scenes/settle_6mm.yaml, then gas from the base. Below lift-off the bed
// pressure gradient follows the Ergun equation at the measured bed porosity; well above
// lift-off it carries the bed's weight. Both references are computed here.
#include <gtest/gtest.h>

#include <cmath>

#include "plumbing/h5.hpp"
#include "process.hpp"

namespace cgc::test {
namespace {

constexpr double kRhoG = 1.2, kEta = 1.8e-5, kRhoS = 1000.0, kG = 9.81, kD = 0.006;

/// Ergun (1952): dp/dy = (rho v0^2 / d) ((1 - eps) / eps^3) (150 eta (1 - eps) / (rho v0 d) + 1.75).
double ergun(double v0, double eps) {
  return (kRhoG * v0 * v0 / kD) * ((1.0 - eps) / (eps * eps * eps)) *
         (150.0 * kEta * (1.0 - eps) / (kRhoG * v0 * kD) + 1.75);
}

/// Runs bed_6mm from the settled bed in `dir`; returns summary.json.
std::string run_bed(const std::string& dir, const std::string& name, double v0, double duration,
                    const std::string& more = "") {
  const std::string out = dir + "/" + name;
  const Finished f = run_command(run_script() + " " + scene_path("bed_6mm.yaml") + " --out " + out +
                                     " --set particles.file=" + dir + "/settle/bed.h5 --set gas.inflow_velocity=" +
                                     std::to_string(v0) + " --set run.duration=" + std::to_string(duration) + more,
                                 900);
  EXPECT_EQ(f.status, 0) << f.output;
  return read_file(out + "/summary.json");
}

// One test, so that the bed is settled once (each ctest test is its own process).
TEST(FluidisedBed, SettlesThenFollowsErgunThenCarriesItsWeight) {
  const std::string dir = fresh_dir("bed6");
  {
    SCOPED_TRACE("settling the 6 mm bed");
    const Finished f = run_command(run_script() + " " + scene_path("settle_6mm.yaml") + " --out " + dir + "/settle", 900);
    ASSERT_EQ(f.status, 0) << f.output;
    const std::string s = read_file(dir + "/settle/summary.json");
    // PAPER.md Table 2 for the 6 mm bed: the bulk packing 0.587 is its grains' volume over the
    // 0.2 m it fills, and 0.619 the packing away from the walls. The packing over the bed's
    // own height lies between: above the first for a bed no taller than 0.2 m, below the
    // second for the looser layers at the walls and the top (measured: 0.601, 0.195 m).
    EXPECT_GT(json_number(s, "bulk_packing_fraction"), 0.586) << s;  // 0.58664 at 0.2 m
    EXPECT_LT(json_number(s, "bulk_packing_fraction"), 0.619) << s;
    EXPECT_NEAR(json_number(s, "bed_height"), 0.20, 0.01) << s;
    EXPECT_NE(s.find("\"settled\": true"), std::string::npos) << s;
  }
  {
    SCOPED_TRACE("below lift-off");
    // v0 = 0.6 m/s is 0.48 of the lift-off velocity (1.26 m/s by Ergun at eps = 0.396): a fixed
    // bed. The gas settles to its steady state within a few relaxation times
    // eps rho_g / beta (~3e-4 s), so 0.05 s is ample. 10%: the bound of the issue; Di
    // Felice's drag itself departs from Ergun by 4-9% at eps 0.41
    // (tests/coupling/test_ergun.cpp).
    const std::string s = run_bed(dir, "low", 0.6, 0.05);
    const double eps = json_number(s, "bed_porosity"), dpdy = json_number(s, "dpdy_mean");
    ASSERT_GT(eps, 0.35);
    ASSERT_LT(eps, 0.45);
    RecordProperty("dpdy_low", std::to_string(dpdy));
    RecordProperty("ergun_low", std::to_string(ergun(0.6, eps)));
    EXPECT_NEAR(dpdy / ergun(0.6, eps), 1.0, 0.10) << s;
    EXPECT_LT(json_number(s, "worst_momentum_residual"), 1e-12) << s;
    EXPECT_LT(json_number(s, "worst_solid_volume_residual"), 1e-12) << s;
    // A fixed bed: its grains creep at well under a few mm/s (measured: 0.7 mm/s while the
    // gas starts up).
    EXPECT_LT(json_number(s, "rms_speed_mean"), 5e-3) << s;
    // The cost accounting: per_step_ms is wall_share in other units.
    const double wall = json_number(s, "wall_seconds"), steps = json_number(s, "coupling_steps");
    ASSERT_GT(steps, 0.0);
    for (const char* part : {"dem", "fluid", "mapping", "forces", "messaging"}) {
      const double share = json_number(s, part, "wall_share");
      EXPECT_GT(share, 0.0) << part;
      EXPECT_LT(share, 1.0) << part;
      EXPECT_NEAR(json_number(s, part, "per_step_ms") * steps / 1e3, share * wall, 1e-9 * wall) << part;
    }
  }
  {
    SCOPED_TRACE("below lift-off, stopped once the gradient is known");
    // run.stop_when with a 0.1% tolerance: the fixed bed's gradient is steady once the gas
    // has started up (a few relaxation times of ~3e-4 s) and the bed has stopped creeping,
    // so the run stops once a whole window (0.1 s) after the transient is flat, well before
    // its 0.3 s, with the gradient of the full-length run within 0.5% (the bound of the issue).
    const std::string full = run_bed(dir, "low_full", 0.8, 0.3);
    const std::string early = run_bed(dir, "low_stop", 0.8, 0.3, " --set 'run.stop_when={tolerance: 1.0e-3}'");
    const double t_stop = json_number(early, "sim_seconds");
    RecordProperty("stop_when_seconds", std::to_string(t_stop));
    EXPECT_LT(t_stop, 0.2) << early;
    EXPECT_GE(t_stop, 0.1) << early;
    EXPECT_NE(early.find("\"precision_reached\": true"), std::string::npos) << early;
    EXPECT_NEAR(json_number(early, "mean", "bed_pressure_gradient") / json_number(full, "dpdy_mean"), 1.0, 0.005)
        << early;
    // Skipping (run.skip): the bed falls asleep within about 0.1 s (its grains quiescent
    // for 5 ms), so most of the run's particle-steps are slept, the DEM answers with the
    // few grains that moved, and the gas is held while it and the bed are steady. The
    // gradient stays within 0.5% of the run without skipping (the bound of the issue).
    const std::string skipping = " --set run.skip.sleep=true --set run.skip.steady_gas=true";
    const std::string skip = run_bed(dir, "low_skip", 0.8, 0.3, skipping + " --threads 1");
    EXPECT_NEAR(json_number(skip, "dpdy_mean") / json_number(full, "dpdy_mean"), 1.0, 0.005) << skip;
    const double n = json_number(skip, "particles"), ticks = json_number(skip, "dem_steps");
    const double steps = json_number(skip, "coupling_steps");
    const double slept = json_number(skip, "particle_steps_slept", "skipped");
    RecordProperty("slept_fraction", std::to_string(slept / (n * ticks)));
    EXPECT_GT(slept, 0.5 * n * ticks) << skip;
    EXPECT_LE(slept, n * ticks) << skip;
    EXPECT_NEAR(json_number(skip, "slept_fraction", "skipped"), slept / (n * ticks), 1e-12) << skip;
    EXPECT_GT(json_number(skip, "asleep_at_end", "skipped"), 0.9 * n) << skip;
    // run.h5's awake_fraction: one row a coupling step, the last one the end's count, and it
    // falls from the whole bed at the start (the gas wakes it) to the few it ends with.
    const auto awake = plumbing::read_dataset(dir + "/low_skip/run.h5", "/series/awake_fraction", "run.h5").values;
    ASSERT_EQ(awake.size(), steps + 1.0);
    EXPECT_EQ(awake.back(), 1.0 - json_number(skip, "asleep_at_end", "skipped") / n);
    EXPECT_EQ(awake.front(), 1.0);
    EXPECT_FALSE(plumbing::has_dataset(dir + "/low_full/run.h5", "/series/awake_fraction"));
    const double partial = json_number(skip, "partial", "dem_answers");
    EXPECT_GT(partial, 0.5 * steps) << skip;
    EXPECT_LE(partial, steps) << skip;
    EXPECT_LE(json_number(skip, "unchanged", "dem_answers"), partial) << skip;
    EXPECT_LE(json_number(skip, "particles_not_sent", "dem_answers"), partial * n) << skip;
    // Every partial answer but the last is mapped once, whole or in part, or not at all.
    const double mapped = json_number(skip, "skipped", "mappings") + json_number(skip, "partial", "mappings");
    EXPECT_LE(mapped, partial) << skip;
    EXPECT_GE(mapped, partial - 1.0) << skip;
    EXPECT_LE(json_number(skip, "fluid_steps_held", "skipped"), steps) << skip;
    // Bit-identical on two threads: the same sleeps and wakes at the same steps, the same
    // partial answers, the same gradient to the last bit.
    const std::string skip2 = run_bed(dir, "low_skip2", 0.8, 0.3, skipping + " --threads 2");
    for (const char* key : {"dpdy_mean", "dpdy_std", "bed_height", "rms_speed", "bed_porosity", "particle_steps_slept", "sleeps", "wakes"})
      EXPECT_EQ(json_number(skip2, key), json_number(skip, key)) << key;
    EXPECT_EQ(json_number(skip2, "partial", "dem_answers"), partial);
    // Skipping off, nothing is skipped.
    EXPECT_EQ(json_number(full, "particle_steps_slept", "skipped"), 0.0) << full;
    EXPECT_EQ(json_number(full, "partial", "dem_answers"), 0.0) << full;
    EXPECT_EQ(json_number(full, "fluid_steps_held", "skipped"), 0.0) << full;
    // A tolerance it cannot reach: the run goes to its end and says so, with status ok.
    const std::string never = run_bed(dir, "low_never", 0.8, 0.06,
                                      " --set 'run.stop_when={tolerance: 1.0e-12, window: 0.001}'");
    EXPECT_NE(never.find("\"status\": \"ok\""), std::string::npos) << never;
    EXPECT_NE(never.find("\"precision_reached\": false"), std::string::npos) << never;
    EXPECT_NE(never.find("\"reason\": \"duration\""), std::string::npos) << never;
    EXPECT_NEAR(json_number(never, "sim_seconds"), 0.06, 1e-9) << never;
  }
  {
    SCOPED_TRACE("above lift-off");
    // v0 = 1.6 m/s, 1.2 x lift-off: the bed expands by 2-5 cm and slugs, the gradient
    // swinging between about 0.6 and 1.4 times the weight with a period near 0.4 s; on
    // average the gas carries the bed's weight, (1 - eps)(rho_s - rho_g) g with eps the
    // porosity of the bed as packed (PAPER.md §4). The mean is over the second half of a
    // 1 s run. 15%: the bound of the issue for this fluctuating mean. (At 2 m/s the
    // whole bed is blown up as one plug against the lid of the 0.3 m box, and the probes
    // then sit in the dilute rain below it: docs/RESULTS.md.)
    const std::string s = run_bed(dir, "high", 1.6, 1.0);
    const double eps = json_number(s, "initial_bed_porosity"), dpdy = json_number(s, "dpdy_mean");
    const double weight = (1.0 - eps) * (kRhoS - kRhoG) * kG;
    RecordProperty("dpdy_high", std::to_string(dpdy));
    RecordProperty("bed_weight", std::to_string(weight));
    EXPECT_NEAR(dpdy / weight, 1.0, 0.15) << s;
    EXPECT_GT(json_number(s, "bed_height_growth"), 0.0) << s;  // it lifted
    // and it stirs: bubbles carry grains at tens of cm/s (measured: 0.16 m/s rms).
    EXPECT_GT(json_number(s, "rms_speed_mean"), 5e-2) << s;
  }
}

}  // namespace
}  // namespace cgc::test
