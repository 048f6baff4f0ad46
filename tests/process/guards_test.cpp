// The stability guards and the automatic coupling interval through the real processes
// (coupler/app/guards.hpp, docs/STABILITY.md "Guards"): a scene beyond a hard limit is
// refused at --check and at the start of a run (exit 2, naming the key and a value that
// passes), a scene just inside it runs; the stability maps' silent points are loud (a
// centre-scheme bed on small cells under a high porosity floor refused at the start, a bed
// blown against the lid stopped by the overlap guard); a bed refused at a fixed interval runs through under
// coupling.interval: auto with the fixed-bed gradient of a short fixed interval, and auto
// runs are bit-identical on one and two threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "process.hpp"

namespace cgc::test {
namespace {

std::string tiny_bed() { return std::string(CGC_SOURCE_DIR) + "/tests/process/tiny_bed.yaml"; }

// tiny_bed.yaml: 1 cm cells, inflow 0.5 m/s. The interstitial gas CFL,
// dt (v0 / (eps h_y) + 2 nu (3 / h^2)) = dt (0.5 / (eps 0.01) + 0.9) /s with the bed's
// porosity eps as --check prints it (its estimate is tested in test_guards.cpp), passes 1
// at dt_1: 2% above is refused, 2% below passes with a warning.
TEST(Guards, CheckRefusesAnIntervalJustAboveTheGasLimitAndPassesOneJustBelow) {
  const Finished probe = run_command(coupler_exe() + " " + tiny_bed() + " --check", 30);
  ASSERT_EQ(probe.status, 0) << probe.output;
  const std::size_t at = probe.output.find("the bed's porosity eps = ");
  ASSERT_NE(at, std::string::npos) << probe.output;
  const double eps = std::stod(probe.output.substr(at + 25));
  const double dt_1 = 1.0 / (0.5 / (eps * 0.01) + 2.0 * (1.8e-5 / 1.2) * 3.0 / 1e-4);
  char above_dt[32], below_dt[32];
  std::snprintf(above_dt, sizeof above_dt, "%.6g", 1.02 * dt_1);
  std::snprintf(below_dt, sizeof below_dt, "%.6g", 0.98 * dt_1);
  const Finished above = run_command(coupler_exe() + " " + tiny_bed() + " --check --set coupling.interval=" + above_dt, 30);
  EXPECT_EQ(above.status, 2) << above.output;
  EXPECT_NE(above.output.find("coupling.interval: gas CFL (interstitial) is 1.02, above its limit 1; passes at "
                              "coupling.interval <= "),
            std::string::npos)
      << above.output;
  const Finished below = run_command(coupler_exe() + " " + tiny_bed() + " --check --set coupling.interval=" + below_dt, 30);
  EXPECT_EQ(below.status, 0) << below.output;
  EXPECT_NE(below.output.find("warning: gas CFL (interstitial) = 0.98"), std::string::npos) << below.output;
}

TEST(Guards, ARunBeyondAHardLimitIsRefusedBeforeItsFirstStep) {
  // A contact so soft that a grain striking the base at the inflow speed (or a fall through
  // the box) goes a quarter of its diameter deep: refused by the run's start, from the
  // DEM's own step, with exit 2 and nothing stepped.
  const std::string dir = fresh_dir("guard_soft");
  const Finished f = run_command(run_script() + " " + tiny_bed() + " --out " + dir + " --set dem.stiffness=20 --set gas.inflow_velocity=1", 120);
  EXPECT_EQ(f.status, 2) << f.output;
  EXPECT_NE(f.output.find("dem.stiffness: peak overlap / diameter is"), std::string::npos) << f.output;
  EXPECT_NE(f.output.find("passes at dem.stiffness >= "), std::string::npos) << f.output;
  const std::string summary = read_file(dir + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"bad_input\""), std::string::npos) << summary;
  EXPECT_EQ(json_number(summary, "coupling_steps"), 0.0) << summary;
}

// The porosity map's worst silent point (docs/STABILITY.md "The porosity floor": the centre
// scheme on 0.5 cm cells with floor 0.2-0.3 floored 43% of the cells at every step and
// ended "ok" 31-65% low), on the tiny bed: each 6 mm grain of its lattice (6.6 mm apart,
// one centre per 5 mm cell at most) leaves its cell a porosity of 1 - 0.905 = 0.095, so a
// floor of 0.3 acts on all 80 occupied cells of 648 (12%): refused before the first step,
// naming the floor at which at most 1% of the cells would be floored (0.095: the lowest).
TEST(Guards, ACentreSchemeBedOnSmallCellsWithAHighFloorIsRefusedAtTheStart) {
  const std::string dir = fresh_dir("guard_floor");
  const Finished f = run_command(run_script() + " " + tiny_bed() + " --out " + dir +
                                     " --set fluid.cells=[6,18,6] --set coupling.porosity_scheme=centre"
                                     " --set coupling.porosity_floor=0.3",
                                 120);
  EXPECT_EQ(f.status, 2) << f.output;
  const std::string summary = read_file(dir + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"bad_input\""), std::string::npos) << summary;
  EXPECT_EQ(json_number(summary, "coupling_steps"), 0.0) << summary;
  const std::string head = "coupling.porosity_floor: porosity floor share at the start is 0.123, above its limit 0.01; "
                           "passes at coupling.porosity_floor <= ";
  const std::size_t at = summary.find(head);
  ASSERT_NE(at, std::string::npos) << summary;
  const double floor = std::stod(summary.substr(at + head.size()));
  EXPECT_GT(floor, 0.09) << summary;  // 1 - (pi/6) 0.006^3 / 0.005^3 = 0.0952, rounded down
  EXPECT_LE(floor, 1.0 - std::acos(-1.0) / 6.0 * 216.0 / 125.0) << summary;
}

// The inflow map's silent point (the 6 mm bed at 3 m/s: the plug crushed against the lid,
// 6.3% of a diameter, "ok"), on the tiny bed made light (200 kg/m^3) and soft (700 N/m)
// in a box 25 cm tall: at 8 m/s the gas throws the whole bed up as a plug, which strikes
// the lid at about 0.09 s. The start-up forecast (a single wall impact at 8 m/s: 0.18 of
// a diameter) warns but does not refuse; the watch stops the run at the strike, naming the
// overlap, its particle and a stiffness. Measured on five lattice seeds: 7.3% to 12.5% of
// a diameter at the strike, all well above the 5% stop.
TEST(Guards, ABedBlownAgainstTheLidIsStoppedByTheOverlapGuard) {
  const std::string dir = fresh_dir("guard_lid");
  const Finished f = run_command(run_script() + " " + tiny_bed() + " --out " + dir +
                                     " --set gas.inflow_velocity=8 --set dem.stiffness=700"
                                     " --set particles.fill.density=200 --set box.hi=[0.03,0.25,0.03]"
                                     " --set fluid.cells=[3,25,3] --set coupling.interval=4e-4 --set run.duration=0.2",
                                 120);
  EXPECT_EQ(f.status, 1) << f.output;
  EXPECT_NE(f.output.find("warn: guard: peak overlap / diameter = 0.178"), std::string::npos) << f.output;
  const std::string summary = read_file(dir + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  const std::string head = "\"error\": \"the largest contact overlap is ";
  const std::size_t at = summary.find(head);
  ASSERT_NE(at, std::string::npos) << summary;
  const double overlap = std::stod(summary.substr(at + head.size()));
  EXPECT_GT(overlap, 0.05) << summary;
  const std::string error = summary.substr(at, summary.find('\n', at) - at);
  EXPECT_NE(error.find(" of a diameter (particle "), std::string::npos) << error;
  EXPECT_NE(error.find("above the limit 0.05"), std::string::npos) << error;
  const std::size_t k_at = error.find("passes at dem.stiffness >= ");
  ASSERT_NE(k_at, std::string::npos) << error;
  EXPECT_GE(std::stod(error.substr(k_at + 27)), 700.0 * std::pow(overlap / 0.05, 2)) << error;
  // Stopped at the strike, not before the plug left the bed nor at the end of the run.
  const double steps = json_number(summary, "coupling_steps");
  EXPECT_GT(steps * 4e-4, 0.05) << summary;
  EXPECT_LT(steps * 4e-4, 0.15) << summary;
}

// The tiny bed at 0.5 m/s (below its lift-off of about 1.4 m/s) for 0.4 s, the mean
// gradient of the second half: refused at a fixed 25 ms interval (gas CFL 1.8), it runs
// under auto with that as its longest interval, and its gradient is that of a fixed 0.5 ms
// within 1% (the bound; a fixed bed's gradient is the steady Ergun-like drag, set
// by the porosity, not by the step). Both runs start from one bed, settled first without
// gas: a bed poured in each run packs differently in each (80 grains: porosities 0.629 and
// 0.617 were seen), which moves the gradient by more than the bound.
TEST(AutoInterval, ABedRefusedAtAFixedIntervalRunsUnderAutoWithTheGradientOfAShortOne) {
  const std::string sets = " --set run.duration=0.4 --set output.frame_interval=0.1";
  const Finished refused = run_command(coupler_exe() + " " + tiny_bed() + " --check" + sets + " --set coupling.interval=0.025", 30);
  ASSERT_EQ(refused.status, 2) << refused.output;

  const std::string settled = fresh_dir("auto_settle");
  const Finished poured = run_command(run_script() + " " + tiny_bed() + " --out " + settled +
                                          " --set fluid.model=none --set run.duration=1 --set run.settle_speed=1e-3"
                                          " --set run.settle_min_time=0.1",
                                      120);
  ASSERT_EQ(poured.status, 0) << poured.output;
  // The tiny bed's scene with the settled bed in place of its fill.
  std::string scene = read_file(tiny_bed());
  const std::size_t from = scene.find("particles:\n"), to = scene.find("\n\n", from);
  ASSERT_TRUE(from != std::string::npos && to != std::string::npos) << scene;
  scene.replace(from, to - from, "particles:\n  file: " + settled + "/bed.h5");
  const std::string bed = settled + "/tiny_bed_settled.yaml";
  write_file(bed, scene);

  const std::string fine = fresh_dir("auto_ref"), automatic = fresh_dir("auto_run");
  const Finished a = run_command(run_script() + " " + bed + " --out " + fine + sets + " --set coupling.interval=5e-4", 300);
  ASSERT_EQ(a.status, 0) << a.output;
  const Finished b = run_command(run_script() + " " + bed + " --out " + automatic + sets +
                                     " --set coupling.interval=auto --set coupling.max_interval=0.025", 300);
  ASSERT_EQ(b.status, 0) << b.output;
  const std::string sa = read_file(fine + "/summary.json"), sb = read_file(automatic + "/summary.json");
  const double ga = json_number(sa, "dpdy_mean"), gb = json_number(sb, "dpdy_mean");
  ASSERT_GT(ga, 0.0) << sa;
  EXPECT_NEAR(gb / ga, 1.0, 0.01) << "fixed 0.5 ms: " << ga << " Pa/m, auto: " << gb << " Pa/m";
  const double start = json_number(sb, "start", "automatic_interval");
  EXPECT_LT(start, 0.025) << sb;
  EXPECT_GE(start, 0.025 / 16) << sb;
}

TEST(AutoInterval, IsBitIdenticalOnOneAndTwoThreads) {
  // At 3 m/s the interval halves within the run (IntervalControl), the case that could part.
  const std::string sets = " --set run.duration=0.15 --set coupling.interval=auto --set gas.inflow_velocity=3.0";
  const std::string one = fresh_dir("auto_t1"), two = fresh_dir("auto_t2");
  ASSERT_EQ(run_command(run_script() + " " + tiny_bed() + sets + " --out " + one + " --threads 1", 300).status, 0);
  ASSERT_EQ(run_command(run_script() + " " + tiny_bed() + sets + " --out " + two + " --threads 2", 300).status, 0);
  const std::string s = read_file(one + "/summary.json");
  EXPECT_GT(json_number(s, "halvings", "automatic_interval"), 0.0) << s;
  const Finished same = run_command(script("compare_runs") + " --other-threads " + one + " " + two, 120);
  EXPECT_EQ(same.status, 0) << same.output;
}

}  // namespace
}  // namespace cgc::test
