// An open domain through the real processes (dem.walls.y_max: false; docs/STABILITY.md
// "Particles leaving an open domain"): the tiny bed blown far past lift-off leaves the box
// through its open top; the run ends "ok", each grain that left is counted once, with its
// mass, in the series and the summary, and the frames and bed.h5 hold those left in the
// box. Under the lid (the same scene with y_max: true) nothing leaves.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "plumbing/h5.hpp"
#include "process.hpp"

namespace cgc::test {
namespace {

std::string tiny_bed() { return std::string(CGC_SOURCE_DIR) + "/tests/process/tiny_bed.yaml"; }

// 8 m/s through the 80 grains of 6 mm, 1000 kg/m^3 (tiny_bed.yaml): the slip drag exceeds the
// bed's weight several times over (lift-off is about 1.4 m/s), and the bed, 3.4 cm deep in a
// 9 cm box, is thrown out of the top. 0.2 ms steps keep the interstitial gas CFL below 0.5.
const std::string kBlown = " --set gas.inflow_velocity=8 --set coupling.interval=2e-4 --set run.duration=0.3"
                           " --set output.frame_interval=0.05";

TEST(OpenDomain, ABedBlownOutOfAnOpenTopIsCountedNotAnError) {
  const std::string dir = fresh_dir("open_top");
  const Finished f = run_command(run_script() + " " + tiny_bed() + " --out " + dir + kBlown + " --set dem.walls.y_max=false", 300);
  ASSERT_EQ(f.status, 0) << f.output;
  const std::string summary = read_file(dir + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"ok\""), std::string::npos) << summary;
  const double left = json_number(summary, "particles", "removed");
  ASSERT_GT(left, 0.0) << summary;
  ASSERT_LE(left, 80.0) << summary;
  // Each grain's mass from its size and density: rho pi d^3 / 6.
  const double grain = 1000.0 * std::numbers::pi * 0.006 * 0.006 * 0.006 / 6.0;
  EXPECT_NEAR(json_number(summary, "mass", "removed"), left * grain, 1e-12 * 80 * grain) << summary;
  EXPECT_NEAR(json_number(summary, "mass_fraction", "removed"), left / 80.0, 1e-12) << summary;

  // The series: the count never falls, never exceeds the grains, ends at the summary's.
  const std::string h5 = dir + "/run.h5";
  const auto count = plumbing::read_dataset(h5, "/series/particles_removed", "run.h5").values;
  const auto mass = plumbing::read_dataset(h5, "/series/mass_removed", "run.h5").values;
  ASSERT_EQ(count.size(), mass.size());
  ASSERT_GT(count.size(), 100u);
  EXPECT_EQ(count.front(), 0.0);
  for (std::size_t k = 1; k < count.size(); ++k) {
    EXPECT_GE(count[k], count[k - 1]) << "row " << k;
    EXPECT_NEAR(mass[k], count[k] * grain, 1e-12 * 80 * grain) << "row " << k;
  }
  EXPECT_EQ(count.back(), left);

  // The last frame and bed.h5 hold the grains left in the box, every one inside it.
  const std::size_t in_box = 80 - static_cast<std::size_t>(left);
  const auto frame = plumbing::read_dataset(h5, "/frames/6/particles/position", "run.h5").values;  // t = 0.3 s
  EXPECT_EQ(frame.size(), 3 * in_box);
  if (in_box > 0) {
    const auto bed = plumbing::read_dataset(dir + "/bed.h5", "/particles/position", "bed.h5").values;
    ASSERT_EQ(bed.size(), 3 * in_box);
    for (std::size_t i = 0; i < in_box; ++i) EXPECT_LE(bed[3 * i + 1], 0.09) << i;
  }
}

// A grain thrown up out of a sleeping bed under a held gas (the partial answers, the
// partial re-mapping and the kept forces of run.skip): it leaves by the open top of a 0.6 m
// box, the whole mapping that follows counts it out (the solid volume's residual stays at
// round-off), and it leaves no earlier than a drag-free throw would (y0 + v0 t - g t^2 / 2
// = 0.6 m at t = 0.230 s; the gas, slower than the grain throughout, only slows it) and
// within 20% later (its drag at a slip of 3 m/s is a few per cent of its weight: its
// terminal velocity in air is about 14 m/s).
TEST(OpenDomain, AGrainLeavingASleepingBedIsCountedOut) {
  const std::string dir = fresh_dir("open_asleep");
  const Finished f = run_command(
      run_script() + " " + tiny_bed() + " --out " + dir +
          " --set dem.walls.y_max=false --set 'box.hi=[0.03, 0.6, 0.03]' --set 'fluid.cells=[3, 60, 3]'"
          " --set 'particles.list=[{diameter: 0.006, position: [0.015, 0.1, 0.015], velocity: [0, 3.3, 0]}]'"
          " --set run.duration=0.5 --set run.skip.sleep=true --set run.skip.steady_gas=true --set run.skip.sleep_speed=0.02"
          " --set run.skip.sleep_force=0.3 --set run.skip.gas_tolerance=1e-2 --set gas.inflow_velocity=0.2",
      300);
  ASSERT_EQ(f.status, 0) << f.output;
  const std::string summary = read_file(dir + "/summary.json");
  EXPECT_EQ(json_number(summary, "particles", "removed"), 1.0) << summary;
  EXPECT_GT(json_number(summary, "partial", "mappings"), 0.0) << summary;
  EXPECT_GT(json_number(summary, "fluid_steps_held"), 0.0) << summary;
  EXPECT_LT(json_number(summary, "worst_solid_volume_residual", "coupling"), 1e-12) << summary;
  const auto count = plumbing::read_dataset(dir + "/run.h5", "/series/particles_removed", "run.h5").values;
  const auto time = plumbing::read_dataset(dir + "/run.h5", "/series/time", "run.h5").values;
  ASSERT_EQ(count.size(), time.size());
  std::size_t k = 0;
  while (k < count.size() && count[k] == 0.0) ++k;
  ASSERT_LT(k, count.size());
  const double v0 = 3.3, t_free = (v0 - std::sqrt(v0 * v0 - 2.0 * 9.81 * 0.5)) / 9.81;
  EXPECT_GE(time[k], t_free) << "left at " << time[k] << " s";
  EXPECT_LE(time[k], 1.2 * t_free) << "left at " << time[k] << " s";
}

TEST(OpenDomain, UnderTheLidNothingLeaves) {
  const std::string dir = fresh_dir("lid_top");
  const Finished f = run_command(run_script() + " " + tiny_bed() + " --out " + dir + kBlown, 300);
  ASSERT_EQ(f.status, 0) << f.output;
  const std::string summary = read_file(dir + "/summary.json");
  EXPECT_EQ(summary.find("\"removed\""), std::string::npos) << "a closed box has nothing to remove: " << summary;
  EXPECT_FALSE(plumbing::has_dataset(dir + "/run.h5", "/series/particles_removed"));
  const auto bed = plumbing::read_dataset(dir + "/bed.h5", "/particles/position", "bed.h5").values;
  ASSERT_EQ(bed.size(), 3u * 80u);
  for (std::size_t i = 0; i < 80; ++i) EXPECT_LE(bed[3 * i + 1], 0.09) << i;
}

}  // namespace
}  // namespace cgc::test
