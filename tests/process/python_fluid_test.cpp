// The swap of the fluid solver, for real: a fluid service written in Python
// (fluid_service/python/plug_flow_service.py, a port of the C++ `plug_flow` model on the
// protobuf bindings of the same .proto) takes fluid_service's place. With gas flowing up
// through the falling-particle column, the coupled run gives the same numbers as the C++
// service to the last bit: the port repeats the C++ floating-point operations in order.
#include <gtest/gtest.h>

#include "plumbing/h5.hpp"
#include "process.hpp"

namespace cgc::test {
namespace {

TEST(PythonFluidService, SameCoupledResultAsTheCppPlugFlow) {
  const std::string sets =
      " --set fluid.model=plug_flow --set gas.inflow_velocity=2.0 --set run.duration=0.3"
      " --set fluid.cells=[2,25,2] --set coupling.drag_law=di_felice --set output.frame_interval=0.1";
  const std::string cpp = fresh_dir("plug_cpp"), py = fresh_dir("plug_py");
  const Finished a = run_command(run_script() + " " + scene_path("falling_particle.yaml") + " --out " + cpp + sets, 300);
  ASSERT_EQ(a.status, 0) << a.output;
  const std::string service = "/usr/bin/python3 " + std::string(CGC_SOURCE_DIR) +
                              "/fluid_service/python/plug_flow_service.py --pb2-dir " + CGC_BINARY_DIR + "/proto/python";
  const Finished b = run_command(run_script() + " " + scene_path("falling_particle.yaml") + " --out " + py + sets +
                                     " --fluid-cmd '" + service + "'",
                                 300);
  ASSERT_EQ(b.status, 0) << b.output << read_file(py + "/fluid.log");
  EXPECT_NE(read_file(py + "/coupler.log").find("plug_flow_service.py"), std::string::npos);

  for (const char* name : {"/series/time", "/series/particle_0/velocity", "/series/particle_1/position",
                           "/series/particle_1/fluid_force", "/series/bed_pressure_gradient",
                           "/frames/3/fields/gas_velocity", "/frames/3/fields/pressure", "/frames/3/fields/porosity",
                           "/frames/3/particles/velocity"}) {
    const auto x = plumbing::read_dataset(cpp + "/run.h5", name, "run.h5").values;
    const auto y = plumbing::read_dataset(py + "/run.h5", name, "run.h5").values;
    ASSERT_EQ(x.size(), y.size()) << name;
    ASSERT_FALSE(x.empty()) << name;
    for (std::size_t i = 0; i < x.size(); ++i) ASSERT_EQ(x[i], y[i]) << name << "[" << i << "]";
  }
  // The gas really flows: the coarse particle feels more than its weight's share of drag.
  const auto u = plumbing::read_dataset(py + "/run.h5", "/frames/3/fields/gas_velocity", "run.h5").values;
  EXPECT_GT(u[1], 1.9);  // interstitial ~ v0 / eps ~ 2 m/s
}

}  // namespace
}  // namespace cgc::test

namespace cgc::test {
namespace {

TEST(InflowSchedule, TheGasFollowsARampInTheScene) {
  // gas.inflow_schedule 0 -> 2 m/s over 0.2 s, through plug_flow in a particle-free column
  // (the two particles take 2e-5 of a cell): the interstitial gas velocity in the frames
  // at 0.1 s and 0.2 s is the ramp's value, to round-off.
  const std::string dir = fresh_dir("schedule");
  const Finished f = run_command(run_script() + " " + scene_path("falling_particle.yaml") + " --out " + dir +
                                     " --set fluid.model=plug_flow --set run.duration=0.2 --set output.frame_interval=0.1"
                                     " --set 'gas.inflow_schedule=[{time: 0, velocity: 0}, {time: 0.2, velocity: 2.0}]'",
                                 120);
  ASSERT_EQ(f.status, 0) << f.output;
  for (int frame : {1, 2}) {
    const auto u = plumbing::read_dataset(dir + "/run.h5", "/frames/" + std::to_string(frame) + "/fields/gas_velocity", "run.h5").values;
    EXPECT_NEAR(u[1], 1.0 * frame, 1e-9) << "frame " << frame;
  }
}

}  // namespace
}  // namespace cgc::test
