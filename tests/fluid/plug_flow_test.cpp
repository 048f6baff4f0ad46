// The `plug_flow` model against the `mac` model, and the registry.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "fluid/mac.hpp"
#include "fluid/plug_flow.hpp"
#include "fluid_test_util.hpp"

namespace cgc::fluid {
namespace {

using test_util::bed_exchange;
using test_util::layer_mean;
using test_util::paper_box;

double layer_pressure(const Model& m, const Grid& g, int j) {
  return layer_mean(g, j, [&](std::size_t c) { return m.fields().pressure[c]; });
}

// Both models on the paper's uniform bed (eps 0.4, beta 1.4e3 kg/(m^3 s) in the lower
// two thirds, v0 = 0.5 m/s, the paper's 10 x 30 x 10 grid). Agreement within 1% (the
// issue's) of the pressure of every bed layer (relative to the base pressure, ~880 Pa)
// and of the bed gradient. The 3D model differs by its wall friction (2 mu / (beta h^2)
// ~ 3e-4 in the bed) and by the gas inertia and duct friction above the bed, which add
// about rho (u_bed^2 - u_free^2) / 2 ~ 0.8 Pa (1e-3) at the bed surface.
TEST(PlugFlow, AgreesWithMacOnAUniformBed) {
  fluid::Setup s = paper_box(10, 0.5);
  auto mac = make_model("mac", s);
  auto plug = make_model("plug_flow", s);
  const Exchange ex = bed_exchange(s.grid, 0.4, 1.4e3, 0.2);
  double t = 0.0;
  const double dt = 1e-3;
  for (int n = 0; n < 100; ++n, t += dt) {
    mac->advance(t, dt, ex);
    plug->advance(t, dt, ex);
  }
  const double p_base = layer_pressure(*plug, s.grid, 0);
  ASSERT_GT(p_base, 500.0);
  for (int j = 0; j < 20; ++j)
    EXPECT_NEAR(layer_pressure(*mac, s.grid, j), layer_pressure(*plug, s.grid, j), 0.01 * p_base)
        << "layer " << j;
  const std::size_t c = s.grid.index(3, 10, 6);
  EXPECT_NEAR(mac->fields().pressure_gradient[c].y / plug->fields().pressure_gradient[c].y, 1.0,
              0.01);
  EXPECT_NEAR(mac->fields().velocity[c].y / plug->fields().velocity[c].y, 1.0, 0.01);
  // The plug-flow fields are uniform per layer over the full grid.
  EXPECT_EQ(plug->fields().pressure[s.grid.index(0, 10, 0)],
            plug->fields().pressure[s.grid.index(9, 10, 9)]);
}

// A layered bed whose porosity changes in time (layers breathe around 0.45 with the phase
// varying in y, d(eps)/dt up to ~1.2 1/s): both models move the gas through continuity
// with the porosity change, so the superficial flux out of the top (v0 minus the rate of
// change of the bed's void volume per area) and the pressure agree. Same 1% as above, plus
// the 3D gas inertia of the now unsteady flow, rho eps du/dt ~ 1 Pa/m against ~4e3 Pa/m.
TEST(PlugFlow, AgreesWithMacOnALayeredBedWhosePorosityChanges) {
  fluid::Setup s = paper_box(10, 0.5);
  auto mac = make_model("mac", s);
  auto plug = make_model("plug_flow", s);
  Exchange ex = bed_exchange(s.grid, 0.45, 1.0e3, 0.2);
  double t = 0.0;
  const double dt = 1e-3;
  for (int n = 0; n < 60; ++n, t += dt) {
    for (int k = 0; k < s.grid.nz; ++k)
      for (int j = 0; j < 20; ++j)
        for (int i = 0; i < s.grid.nx; ++i) {
          const std::size_t c = s.grid.index(i, j, k);
          ex.porosity[c] = 0.45 + 0.02 * std::sin(60.0 * (t + dt) + 0.4 * j);
          ex.beta[c] = 1.0e3 * std::pow(0.45 / ex.porosity[c], 3);
        }
    mac->advance(t, dt, ex);
    plug->advance(t, dt, ex);
  }
  const double p_base = layer_pressure(*plug, s.grid, 0);
  for (int j = 0; j < 20; ++j)
    EXPECT_NEAR(layer_pressure(*mac, s.grid, j), layer_pressure(*plug, s.grid, j), 0.01 * p_base)
        << "layer " << j;
  // Velocity above the bed: the flux leaving the bed, 1D against the 3D cross-section mean
  // (1e-3: the 3D free-gas profile only redistributes that flux across the section).
  const double u3 =
      layer_mean(s.grid, 25, [&](std::size_t c) { return mac->fields().velocity[c].y; });
  EXPECT_NEAR(u3 / plug->fields().velocity[s.grid.index(0, 25, 0)].y, 1.0, 1e-3);
}

TEST(FluidRegistry, OffersTheModelsAndListsThemOnAnUnknownName) {
  EXPECT_TRUE(models().contains("mac"));
  EXPECT_TRUE(models().contains("plug_flow"));
  EXPECT_TRUE(models().contains("uniform"));
  fluid::Setup s = paper_box(2, 0.1);
  try {
    make_model("macc", s);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "fluid.model");
    EXPECT_NE(std::string(e.what()).find("mac, plug_flow"), std::string::npos) << e.what();
  }
  s.gas.density = -1.0;
  EXPECT_THROW(make_model("mac", s), InputError);
  EXPECT_THROW(make_model("plug_flow", s), InputError);
}

}  // namespace
}  // namespace cgc::fluid
