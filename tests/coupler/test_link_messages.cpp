// The links' translation (app/link_messages.hpp): the scene into each service's Setup,
// every setting once and typed, and the services' answers back into the run's structs,
// checked for sizes and finite values.
#include <gtest/gtest.h>

#include "app/link_messages.hpp"
#include "core/error.hpp"
#include "scene_fixture.hpp"

namespace cgc::coupler {
namespace {

namespace wire = cgcosim::wire;

TEST(LinkMessages, DemSetupCarriesTheSceneOnce) {
  const Scene s = testing::small_scene(
      {"dem.gravity=[0, -9.81, 0]", "dem.stiffness=2.0e4", "dem.restitution=0.7",
       "dem.friction=0.3", "dem.tangential_stiffness_ratio=0.25",
       "dem.tangential_damping_ratio=0.5", "dem.skin=0.001", "dem.rotation=false",
       "dem.time_step=1.0e-5", "dem.time_step_fraction=0.04", "dem.walls.y_max=false",
       "dem.options={engine_knob: 3}"});
  wire::DemSetup d;
  messages::dem_setup(s, &d);
  EXPECT_EQ(d.contact_law(), "linear_spring_dashpot");
  EXPECT_EQ(d.contact().k_n(), 2.0e4);
  EXPECT_EQ(d.contact().restitution(), 0.7);
  EXPECT_EQ(d.contact().friction(), 0.3);
  EXPECT_EQ(d.contact().k_t_ratio(), 0.25);
  EXPECT_EQ(d.contact().damping_t_ratio(), 0.5);
  EXPECT_EQ(d.skin(), 0.001);
  EXPECT_TRUE(d.frozen_rotation());
  EXPECT_EQ(d.time_step(), 1.0e-5);
  EXPECT_EQ(d.time_step_fraction(), 0.04);
  EXPECT_EQ(d.coupling_interval(), 1.0e-3);
  EXPECT_EQ(d.gravity().y(), -9.81);
  ASSERT_EQ(d.walls_size(), 6);
  EXPECT_TRUE(d.walls(2));
  EXPECT_FALSE(d.walls(3));
  EXPECT_EQ(d.options().at("engine_knob"), "3");
  ASSERT_EQ(d.radius_size(), 3);
  EXPECT_EQ(d.radius(1), 0.003);
  EXPECT_EQ(d.position_size(), 9);
  EXPECT_EQ(d.position(3), 0.03);
  EXPECT_EQ(d.angular_velocity_size(), 9);
  EXPECT_EQ(d.density(0), 1000.0);
}

// dem.coarse_contact_scaling: kappa multiplies the stiffness by kappa = (d_c/d_f)^3 (PAPER.md
// §1), here (6/3)^3 = 8; the DEM's C_n and k_t follow from it. A bed of several coarse ratios
// has no one kappa, and is refused naming the key.
TEST(LinkMessages, KappaScaledContactsGiveTheDemKappaTimesTheStiffness) {
  const std::vector<std::string> coarse = {"particles.list.0.fine_diameter=0.003",
                                           "particles.list.2.fine_diameter=0.003"};
  wire::DemSetup constant, scaled;
  messages::dem_setup(testing::small_scene(coarse), &constant);
  std::vector<std::string> kappa = coarse;
  kappa.push_back("dem.coarse_contact_scaling=kappa");
  const Scene s = testing::small_scene(kappa);
  messages::dem_setup(s, &scaled);
  EXPECT_EQ(constant.contact().k_n(), 1.0e4);
  EXPECT_DOUBLE_EQ(s.dem.kappa, 8.0);
  EXPECT_DOUBLE_EQ(scaled.contact().k_n(), 8.0e4);
  EXPECT_EQ(scaled.contact().k_t_ratio(), constant.contact().k_t_ratio());
  try {
    testing::small_scene({"dem.coarse_contact_scaling=kappa"});  // kappa 1 and 8
    FAIL() << "mixed coarse ratios were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dem.coarse_contact_scaling"), std::string::npos) << e.what();
  }
}

TEST(LinkMessages, FluidSetupCarriesOnlyTheChosenModelsOptionsTyped) {
  const Scene mac =
      testing::small_scene({"fluid.wall_x=free_slip", "fluid.preconditioner=jacobi",
                            "fluid.convection=false", "fluid.implicit_exchange=false",
                            "fluid.pressure_tolerance=1.0e-6", "fluid.max_iterations=77"});
  wire::FluidSetup f;
  messages::fluid_setup(mac, TimeBase{2.5e-5, 40}, &f);
  EXPECT_EQ(f.tick_seconds(), 2.5e-5);
  EXPECT_EQ(f.ticks_per_step(), 40);
  EXPECT_EQ(f.nx() * f.ny() * f.nz(), 16);
  ASSERT_TRUE(f.has_mac());
  EXPECT_FALSE(f.has_uniform());
  EXPECT_EQ(f.mac().wall_x(), wire::WALL_FREE_SLIP);
  EXPECT_EQ(f.mac().wall_z(), wire::WALL_NO_SLIP);
  EXPECT_EQ(f.mac().preconditioner(), wire::PRECONDITIONER_JACOBI);
  EXPECT_FALSE(f.mac().convection());
  EXPECT_TRUE(f.mac().explicit_exchange());
  EXPECT_EQ(f.mac().pressure_tolerance(), 1.0e-6);
  EXPECT_EQ(f.mac().max_iterations(), 77);
  // A constant inflow is a one-point schedule.
  ASSERT_EQ(f.inflow_time_size(), 1);

  const Scene other = testing::small_scene({"fluid.model=my_cfd", "fluid.options={scheme: QUICK}"});
  wire::FluidSetup g;
  messages::fluid_setup(other, TimeBase{1e-5, 100}, &g);
  EXPECT_FALSE(g.has_mac());
  EXPECT_FALSE(g.has_uniform());
  EXPECT_EQ(g.options().at("scheme"), "QUICK");
}

TEST(LinkMessages, StateAndFieldsDecodeIntoTheRunsStructs) {
  wire::State st;
  for (double v : {1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) st.add_position(v);
  for (double v : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}) st.add_velocity(v);
  for (double v : {0.001, 0.002}) st.add_radius(v);
  st.set_kinetic_energy(7.5);
  st.set_bed_height(0.2);
  st.set_steps_done(42);
  st.mutable_timing()->set_compute_seconds(0.25);
  DemState d;
  messages::take_state(st, 2, true, "dem", d);
  EXPECT_EQ(d.position[1], (Vec3{4, 5, 6}));
  EXPECT_EQ(d.velocity[0], (Vec3{0.1, 0.2, 0.3}));
  EXPECT_EQ(d.radius[1], 0.002);
  EXPECT_TRUE(d.angular_velocity.empty());  // not asked for
  EXPECT_EQ(d.kinetic_energy, 7.5);
  EXPECT_EQ(d.bed_height, 0.2);
  EXPECT_EQ(d.steps_done, 42);
  EXPECT_EQ(d.compute_seconds, 0.25);
  // A wrong length or a non-finite value is refused, naming the field and the sender.
  EXPECT_THROW(messages::take_state(st, 3, false, "dem", d), RunError);
  st.set_velocity(4, std::nan(""));
  try {
    messages::take_state(st, 2, false, "dem_service (pid 7)", d);
    FAIL();
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("State.velocity from dem_service (pid 7)"),
              std::string::npos)
        << e.what();
  }

  wire::Fields f;
  for (double v : {0.0, 1.0, 0.0}) f.add_velocity(v);
  f.add_pressure(12.5);
  for (double v : {0.0, -9.0, 0.0}) f.add_pressure_gradient(v);
  f.set_iterations(9);
  GasState g;
  messages::take_fields(f, 1, "fluid", g);
  EXPECT_EQ(g.velocity[0], (Vec3{0, 1, 0}));
  EXPECT_EQ(g.pressure[0], 12.5);
  EXPECT_EQ(g.pressure_gradient[0].y, -9.0);
  EXPECT_EQ(g.iterations, 9);
}

TEST(LinkMessages, APartialStateUpdatesOnlyTheChangedParticlesAndKeepsTheirOldState) {
  DemState d;
  d.position = {{1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  d.velocity = {{0, 0, 0}, {0, 0.5, 0}, {0, 0, 0}};
  wire::State st;
  st.set_partial(true);
  st.add_changed(1);
  for (double v : {2.0, 2.5, 2.0}) st.add_position(v);
  for (double v : {0.0, 0.0, 0.0}) st.add_velocity(v);  // fell asleep
  st.set_mean_contacts(5.5);
  st.mutable_sleep()->set_asleep(3);
  messages::take_state(st, 3, false, "dem", d);
  EXPECT_TRUE(d.partial);
  EXPECT_FALSE(d.unchanged());
  EXPECT_EQ(d.changed, (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(d.position[1], (Vec3{2, 2.5, 2}));
  EXPECT_EQ(d.velocity[1], (Vec3{}));
  EXPECT_EQ(d.position[0], (Vec3{1, 1, 1}));  // the others as they were
  EXPECT_EQ(d.changed_from_position[0], (Vec3{2, 2, 2}));
  EXPECT_EQ(d.changed_from_velocity[0], (Vec3{0, 0.5, 0}));
  EXPECT_EQ(d.mean_contacts, 5.5);  // the bulk figures always come
  EXPECT_EQ(d.sleep.asleep, 3);
  // Nothing changed: no arrays at all.
  wire::State none;
  none.set_partial(true);
  messages::take_state(none, 3, false, "dem", d);
  EXPECT_TRUE(d.unchanged());
  EXPECT_EQ(d.position[1], (Vec3{2, 2.5, 2}));
  // Ids out of order or out of range, or a partial answer to Setup, are refused.
  wire::State bad = st;
  bad.set_changed(0, 3);
  EXPECT_THROW(messages::take_state(bad, 3, false, "dem", d), RunError);
  EXPECT_THROW(messages::take_state(st, 3, true, "dem", d), RunError);
  // A held gas answer leaves the fields as they were.
  GasState g;
  g.velocity = {{0, 1, 0}};
  wire::Fields held;
  held.set_held(true);
  messages::take_fields(held, 1, "fluid", g);
  EXPECT_TRUE(g.held);
  EXPECT_EQ(g.velocity[0], (Vec3{0, 1, 0}));
  EXPECT_EQ(g.iterations, 0);
}

TEST(LinkMessages, TheDemsStepMustFillTheCouplingInterval) {
  wire::DemStep s;
  s.set_time_step(1e-3 / 83);
  s.set_ticks_per_step(83);
  s.set_contact_time(2.4e-4);
  EXPECT_EQ(messages::take_step(s, 1e-3, "dem").ticks_per_step, 83);
  s.set_ticks_per_step(82);
  EXPECT_THROW(messages::take_step(s, 1e-3, "dem"), RunError);
  s.set_time_step(0.0);
  EXPECT_THROW(messages::take_step(s, 0.0, "dem"), RunError);
}

}  // namespace
}  // namespace cgc::coupler
