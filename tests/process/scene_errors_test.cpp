// Bad scenes: the coupler executable exits 2 with a message that names the field and
// what is allowed, before any service starts, or, for what only a service can judge, at
// the handshake.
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

// Settings that only a service can judge: the DEM's stable step for its law and these
// particles, the contact laws it offers, a model's own options. The run starts, the
// service refuses at the handshake, and the run ends as bad input (exit 2) naming the key.
struct RefusedByService {
  const char* what;
  const char* set;
  const char* message;
};

class ServiceRefusals : public testing::TestWithParam<RefusedByService> {};

TEST_P(ServiceRefusals, ExitTwoNamingTheField) {
  const RefusedByService& b = GetParam();
  const std::string dir = fresh_dir(std::string("refused_") + b.what);
  const Finished f = run_command(run_script() + " " + scene_path("falling_particle.yaml") + " --out " + dir +
                                     " --set '" + b.set + "'",
                                 120);
  EXPECT_EQ(f.status, 2) << f.output;
  EXPECT_NE(f.output.find(b.message), std::string::npos) << "output: " << f.output;
  EXPECT_NE(read_file(dir + "/summary.json").find("\"status\": \"bad_input\""), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Handshake, ServiceRefusals,
    testing::Values(
        RefusedByService{"time_step", "dem.time_step=1e-4", "dem.time_step: 0.0001 s exceeds the stable step of a dense packing"},
        RefusedByService{"contact_law", "dem.contact_law=hertz_mindlin",
                         "dem.contact_law: 'hertz_mindlin' is not offered by dem_service"},
        RefusedByService{"fluid_option", "fluid.options={smoothing: 2}", "fluid.options.smoothing: "}),
    [](const testing::TestParamInfo<RefusedByService>& i) { return std::string(i.param.what); });

}  // namespace
}  // namespace cgc::test
