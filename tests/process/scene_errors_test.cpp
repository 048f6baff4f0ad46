// Bad scenes: the coupler executable exits 2 with a message that names the field and
// what is allowed, before any service starts, or, for what only a service can judge, at
// the handshake.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "plumbing/h5.hpp"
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
        BadScene{"drag_law", "coupling.drag_law=stokes", "coupling.drag_law: 'stokes' is not one of"},
        // Sizes and counts the run could not hold: refused here, not by std::bad_alloc or a
        // wrapped 64-bit count later (a 10^8 fill needs an estimated 205 GiB).
        BadScene{"coupling_steps_overflow", "coupling.interval=1e-300",
                 "coupling.interval: 1e-300 s gives 3e+300 coupling steps over run.duration = 3 s; allowed at most 1e+12"},
        BadScene{"fill_of_1e8", "particles.fill={diameter: 0.002, count: 100000000}",
                 "particles.fill.count: 100000002 particles and 25 gas cells need an estimated"},
        BadScene{"cells_1e12", "fluid.cells=[10000, 10000, 10000]",
                 "fluid.cells: 2 particles and 1000000000000 gas cells need an estimated"},
        BadScene{"box_inverted", "box.hi=[0.1, -1, 0.1]", "box.hi: must exceed box.lo in every component"}),
    [](const testing::TestParamInfo<BadScene>& i) { return std::string(i.param.what); });

TEST(SceneErrorsFile, MissingSectionInAFileIsNamed) {
  const std::string dir = fresh_dir("scene_missing");
  std::ofstream(dir + "/s.yaml") << "name: x\nparticles:\n  list:\n    - {diameter: 0.002, position: [0.5, 0.5, 0.5]}\nrun: {duration: 1}\n";
  const Finished f = run_command(coupler_exe() + " " + dir + "/s.yaml --check", 30);
  EXPECT_EQ(f.status, 2) << f.output;
  EXPECT_NE(f.output.find("box.lo: missing"), std::string::npos) << f.output;
}

// A saved bed (particles.file) with a value no scene may give is refused at --check,
// naming the key, the particle and the allowed range.
TEST(SceneErrorsFile, SavedBedWithANegativeRadiusOrANonFinitePositionIsRefused) {
  const std::string dir = fresh_dir("scene_bad_bed");
  struct Case {
    int particle, component;
    double value;
    const char* message;
  };
  for (const Case& c : {Case{1, -1, -0.001, "particle 1 has radius -0.001; allowed (0, 5] m"},
                        Case{0, 1, std::nan(""), "particle 0 has a position component .nan; allowed finite"},
                        Case{1, 2, HUGE_VAL, "particle 1 has a position component .inf; allowed finite"}}) {
    const std::string bed = dir + "/bed" + std::to_string(c.particle) + std::to_string(c.component) + ".h5";
    {
      std::vector<double> x = {0.025, 24.5, 0.05, 0.075, 24.5, 0.05}, v(6, 0.0), r = {0.001, 0.003},
                          df = {0.002, 0.002}, rho = {1000.0, 1000.0};
      if (c.component < 0) r[c.particle] = c.value;
      else x[3 * c.particle + c.component] = c.value;
      plumbing::RunFile f(bed);
      f.write("/particles/position", x.data(), {2, 3});
      f.write("/particles/velocity", v.data(), {2, 3});
      f.write("/particles/radius", r.data(), {2});
      f.write("/particles/fine_diameter", df.data(), {2});
      f.write("/particles/density", rho.data(), {2});
    }
    const Finished f = run_command(coupler_exe() + " " + scene_path("falling_particle.yaml") +
                                       " --check --set 'particles.list=[]' --set particles.file=" + bed,
                                   30);
    EXPECT_EQ(f.status, 2) << f.output;
    EXPECT_NE(f.output.find("particles.file: '" + bed + "': " + c.message), std::string::npos) << f.output;
  }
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
