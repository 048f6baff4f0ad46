// Bad scenes: the coupler executable exits 2 with a message that names the field and
// what is allowed, before any service starts.
#include <gtest/gtest.h>

#include <fstream>

#include "process.hpp"

namespace cgc::test {
namespace {

struct BadScene {
  const char* what;
  const char* set;       ///< the --set that breaks the scene
  const char* message;   ///< must appear in the output
};

class SceneErrors : public testing::TestWithParam<BadScene> {};

TEST_P(SceneErrors, ExitTwoNamingTheField) {
  const BadScene& b = GetParam();
  const Finished f = run_command(coupler_exe() + " " + scene_path("falling_particle.yaml") + " --check --set '" + b.set + "'", 30);
  EXPECT_EQ(f.status, 2) << f.output;
  EXPECT_NE(f.output.find(b.message), std::string::npos) << "output: " << f.output;
}

INSTANTIATE_TEST_SUITE_P(
    Coupler, SceneErrors,
    testing::Values(
        BadScene{"missing", "run.duration=", "run.duration: missing (required: simulated time)"},
        BadScene{"wrong_type", "gas.density=dense", "gas.density: expected a number, got 'dense'"},
        BadScene{"out_of_range", "dem.restitution=1.5", "dem.restitution: 1.5 is out of range; allowed (0, 1]"},
        BadScene{"unknown_key", "gas.viscocity=1e-5", "gas.viscocity: unknown key; did you mean 'gas.viscosity'?"},
        BadScene{"list_entry", "particles.list.1.diameter=-0.006", "particles.list[1].diameter: -0.006 is out of range; allowed (0, 10] m"},
        BadScene{"time_step", "dem.time_step=1e-4", "dem.time_step: 0.0001 s exceeds the stable step of a dense packing"},
        BadScene{"drag_law", "coupling.drag_law=stokes", "coupling.drag_law: 'stokes' is not one of"}),
    [](const testing::TestParamInfo<BadScene>& i) { return std::string(i.param.what); });

TEST(SceneErrorsFile, MissingSectionInAFileIsNamed) {
  const std::string dir = fresh_dir("scene_missing");
  std::ofstream(dir + "/s.yaml") << "name: x\nparticles:\n  list:\n    - {diameter: 0.002, position: [0.5, 0.5, 0.5]}\nrun: {duration: 1}\n";
  const Finished f = run_command(coupler_exe() + " " + dir + "/s.yaml --check", 30);
  EXPECT_EQ(f.status, 2) << f.output;
  EXPECT_NE(f.output.find("box.lo: missing"), std::string::npos) << f.output;
}

TEST(SceneErrorsFile, ScriptsRunRefusesBadInputWithoutStartingServices) {
  const std::string dir = fresh_dir("scene_run_refused");
  const Finished f = run_command(run_script() + " " + scene_path("falling_particle.yaml") + " --out " + dir + "/out --set gas.density=0", 60);
  EXPECT_EQ(f.status, 2) << f.output;
  EXPECT_NE(f.output.find("gas.density: 0 is out of range"), std::string::npos) << f.output;
  EXPECT_EQ(read_file(dir + "/out/dem.log"), "");  // nothing was started
}

}  // namespace
}  // namespace cgc::test
