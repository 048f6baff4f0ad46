// The coupling schemes driven against in-process fakes of the two services: the order of
// the messages (docs/PROTOCOL.md), which gas the particles' forces come from, and the
// exactness of the serial exchange.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "app/interphase.hpp"
#include "app/scheme.hpp"
#include "core/error.hpp"
#include "core/grid.hpp"
#include "scene_fixture.hpp"

namespace cgc::coupler {
namespace {

using Calls = std::vector<std::string>;

/// A DEM whose particles stay where they are; it logs every call and keeps the forces.
class FakeDem final : public DemPeer {
 public:
  explicit FakeDem(Calls& log) : log_(log) {}
  void send_forces(Tick tick, const ForcesOut& f) override {
    log_.push_back("dem.forces@" + std::to_string(tick));
    force.assign(f.force.begin(), f.force.end());
    beta.assign(f.beta.begin(), f.beta.end());
  }
  void advance(Tick from, Tick until, bool spin) override {
    log_.push_back("dem.advance@" + std::to_string(from) + "-" + std::to_string(until) +
                   (spin ? "+spin" : ""));
  }
  void await_state(Tick tick, DemState&) override {
    log_.push_back("dem.await@" + std::to_string(tick));
  }
  std::vector<Vec3> force;
  std::vector<double> beta;

 private:
  Calls& log_;
};

/// A gas that rises at 0.1 m/s per tick of simulated time: still at tick 0, moving after.
class FakeFluid final : public FluidPeer {
 public:
  explicit FakeFluid(Calls& log) : log_(log) {}
  void send_exchange(Tick tick, const ExchangeOut& x) override {
    log_.push_back("fluid.exchange@" + std::to_string(tick));
    beta_cells = std::vector<double>(x.beta.begin(), x.beta.end());
  }
  void advance(Tick from, Tick until) override {
    log_.push_back("fluid.advance@" + std::to_string(from) + "-" + std::to_string(until));
  }
  void await_fields(Tick tick, GasState& into) override {
    log_.push_back("fluid.await@" + std::to_string(tick));
    for (Vec3& u : into.velocity) u = {0.0, 0.1 * static_cast<double>(tick), 0.0};
  }
  std::vector<double> beta_cells;

 private:
  Calls& log_;
};

struct Rig {
  Scene scene = testing::small_scene();
  CouplerState state = testing::state_of(scene);
  Grid grid{2, 4, 2, scene.box_lo, scene.box_hi};
  Interphase interphase{scene, grid, 0.006};
  Calls log;
  FakeDem dem{log};
  FakeFluid fluid{log};
  std::unique_ptr<CouplingScheme> make(const std::string& name) {
    return make_scheme(name, SchemeParts{dem, &fluid, &interphase});
  }
};

TEST(Schemes, SerialAdvancesTheGasFirstAndPushesTheParticlesWithTheNewGas) {
  Rig r;
  r.make("serial")->step(10, false, r.state);
  EXPECT_EQ(r.log, (Calls{"fluid.exchange@0", "fluid.advance@0-10", "fluid.await@10",
                          "dem.forces@0", "dem.advance@0-10", "dem.await@10"}));
  // Still particles in gas now rising at 1 m/s: drag up, F_i = beta_i * 1 m/s (no gravity,
  // so no buoyancy; the fake gas has no pressure gradient).
  ASSERT_EQ(r.dem.force.size(), 3u);
  for (const Vec3& f : r.dem.force) {
    EXPECT_GT(f.y, 0.0);
    EXPECT_EQ(f.x, 0.0);
    EXPECT_EQ(f.z, 0.0);
  }
  // The gas felt exactly minus what the particles got (forces.hpp), and the scheme says so.
  EXPECT_LT(r.state.stats.worst_momentum_residual, 1e-14);
  EXPECT_GT(r.state.costs.forces, 0.0);
}

TEST(Schemes, ParallelPushesTheParticlesWithTheGasOfTheStepsStart) {
  Rig r;
  r.make("parallel")->step(10, false, r.state);
  EXPECT_EQ(r.log, (Calls{"fluid.exchange@0", "fluid.advance@0-10", "dem.forces@0",
                          "dem.advance@0-10", "fluid.await@10", "dem.await@10"}));
  // The gas of tick 0 is still: no force at all.
  for (const Vec3& f : r.dem.force) EXPECT_EQ(f, Vec3{});
  // The lagged forces do not balance the gas's exchange, so no residual is claimed.
  EXPECT_EQ(r.state.stats.worst_momentum_residual, 0.0);
}

TEST(Schemes, LinearisedDragSendsBetaAndOnlyThePressureForce) {
  Rig r;
  r.scene = testing::small_scene({"coupling.linearised_drag=true"});
  Interphase interphase(r.scene, r.grid, 0.006);
  make_scheme("serial", SchemeParts{r.dem, &r.fluid, &interphase})->step(10, false, r.state);
  ASSERT_EQ(r.dem.beta.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GT(r.dem.beta[i], 0.0);
    EXPECT_EQ(r.dem.force[i], Vec3{});  // no gradient, no gravity: no pressure force
  }
}

TEST(Schemes, DemOnlyAsksTheDemAloneAndPassesTheSpinRequest) {
  Rig r;
  make_scheme("dem_only", SchemeParts{r.dem})->step(5, true, r.state);
  EXPECT_EQ(r.log, (Calls{"dem.advance@0-5+spin", "dem.await@5"}));
}

TEST(Schemes, UnknownOrUnfitSchemesAreRefusedNamingTheKey) {
  Rig r;
  try {
    r.make("jacobi");
    FAIL() << "an unknown scheme was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "coupling.scheme");
    EXPECT_NE(std::string(e.what()).find("valid: dem_only, parallel, serial"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(make_scheme("serial", SchemeParts{r.dem}), InputError);
}

}  // namespace
}  // namespace cgc::coupler
