// The output of a short fluid run through the real processes: run.xdmf indexes every frame
// of run.h5 the way tests/process/check_xdmf.py demands (what ParaView needs to read it),
// and summary.json's pressure drop is the second-half mean of run.h5's series.
#include <gtest/gtest.h>

#include <cmath>

#include "plumbing/h5.hpp"
#include "process.hpp"

namespace cgc::test {
namespace {

TEST(FluidRunOutput, XdmfIndexesEveryFrameAndThePressureDropIsSummarised) {
  const std::string dir = fresh_dir("xdmf");
  // The falling spheres in a `mac` gas blown up from the base, on cells of three different
  // counts so that a swapped axis shows; five frames.
  const Finished f = run_command(
      run_script() + " " + scene_path("falling_particle.yaml") + " --out " + dir +
          " --set fluid.model=mac --set fluid.cells=[2,25,3] --set gas.inflow_velocity=0.5"
          " --set run.duration=0.04 --set output.frame_interval=0.01",
      300);
  ASSERT_EQ(f.status, 0) << f.output;
  const Finished check = run_command(
      std::string("/usr/bin/python3 ") + CGC_SOURCE_DIR + "/tests/process/check_xdmf.py " + dir,
      60);
  EXPECT_EQ(check.status, 0) << check.output;

  const std::string summary = read_file(dir + "/summary.json");
  const plumbing::Dataset t = plumbing::read_dataset(dir + "/run.h5", "/series/time", "test");
  const plumbing::Dataset drop =
      plumbing::read_dataset(dir + "/run.h5", "/series/bed_pressure_drop", "test");
  ASSERT_EQ(drop.values.size(), t.values.size());
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < t.values.size(); ++k)
    if (t.values[k] >= 0.5 * t.values.back()) sum += drop.values[k], ++n;
  ASSERT_GT(n, 1);
  EXPECT_GT(sum / n, 0.0) << "the gas is blown upwards: its pressure falls";
  EXPECT_NEAR(json_number(summary, "pressure_drop_mean"), sum / n, 1e-9 * std::fabs(sum / n))
      << summary;
  EXPECT_GE(json_number(summary, "pressure_drop_std"), 0.0) << summary;
}

}  // namespace
}  // namespace cgc::test
