// scripts/sweep: one scene at several values of a key through the real processes, a
// table of the runs, finished runs of the same scene kept when the sweep is run again (with
// other thread counts too),
// and a bad value refused before anything runs (exit 2, naming the key).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "process.hpp"

namespace cgc::test {
namespace {

long long mtime_ns(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return -1;
  return static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
}

TEST(Sweep, RunsEveryValueTabulatesThemAndKeepsFinishedRuns) {
  const std::string dir = fresh_dir("sweep");
  const std::string cmd = script("sweep") + " " + scene_path("falling_particle.yaml") +
                          " gas.viscosity=1.8e-5,3.6e-5 --out " + dir + " --set run.duration=0.05";
  const Finished first = run_command(cmd, 120);
  ASSERT_EQ(first.status, 0) << first.output;
  // Each run got its value: the summaries carry the gas the coupler used.
  for (const char* v : {"1.8e-5", "3.6e-5"}) {
    const std::string summary = read_file(dir + "/viscosity_" + v + "/summary.json");
    EXPECT_NE(summary.find("\"status\": \"ok\""), std::string::npos) << v;
    EXPECT_DOUBLE_EQ(json_number(summary, "viscosity", "gas"), std::stod(v));
  }
  const std::string csv = read_file(dir + "/sweep.csv");
  EXPECT_EQ(csv.rfind("value,status,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\n1.8e-5,ok,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n3.6e-5,ok,"), std::string::npos) << csv;

  const long long before = mtime_ns(dir + "/viscosity_1.8e-5/summary.json");
  const Finished again = run_command(cmd, 120);
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("gas.viscosity = 1.8e-5: kept"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("gas.viscosity = 3.6e-5: kept"), std::string::npos) << again.output;
  EXPECT_EQ(mtime_ns(dir + "/viscosity_1.8e-5/summary.json"), before);

  // Other thread counts and timeouts do not change the results: the runs are still kept.
  const Finished other =
      run_command(cmd + " --set dem.threads=2 --set fluid.threads=1 --set run.step_timeout=200", 120);
  ASSERT_EQ(other.status, 0) << other.output;
  EXPECT_NE(other.output.find("gas.viscosity = 1.8e-5: kept"), std::string::npos) << other.output;
  EXPECT_EQ(mtime_ns(dir + "/viscosity_1.8e-5/summary.json"), before);
  // A longer run is another result: run again.
  const Finished longer = run_command(cmd + " --set run.duration=0.06", 120);
  ASSERT_EQ(longer.status, 0) << longer.output;
  EXPECT_EQ(longer.output.find(": kept"), std::string::npos) << longer.output;
}

TEST(Sweep, ABadValueIsRefusedBeforeAnythingRuns) {
  const std::string dir = fresh_dir("sweep_bad");
  const Finished f = run_command(script("sweep") + " " + scene_path("falling_particle.yaml") +
                                     " gas.viscosity=1.8e-5,-1 --out " + dir, 60);
  EXPECT_EQ(f.status, 2) << f.output;
  EXPECT_NE(f.output.find("gas.viscosity"), std::string::npos) << f.output;
  EXPECT_EQ(read_file(dir + "/viscosity_1.8e-5/summary.json"), "");
}

}  // namespace
}  // namespace cgc::test
