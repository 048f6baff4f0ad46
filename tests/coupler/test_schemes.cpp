// The coupling schemes driven against in-process fakes of the two services: the order of
// the messages (docs/PROTOCOL.md), which gas the particles' forces come from, and the
// exactness of the serial exchange.
#include <gtest/gtest.h>

#include <algorithm>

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
    log_.push_back("dem.forces@" + std::to_string(tick) + (f.partial ? " partial" : ""));
    if (f.partial) {  // as dem_service: only the changed particles' forces are new
      for (std::size_t k = 0; k < f.changed.size(); ++k) force[f.changed[k]] = f.force[k];
      return;
    }
    force.assign(f.force.begin(), f.force.end());
    beta.assign(f.beta.begin(), f.beta.end());
  }
  void advance(Tick from, Tick until, bool spin) override {
    log_.push_back("dem.advance@" + std::to_string(from) + "-" + std::to_string(until) +
                   (spin ? "+spin" : ""));
  }
  void await_state(Tick tick, DemState& into) override {
    log_.push_back("dem.await@" + std::to_string(tick));
    if (asleep) {  // a sleeping bed: a partial answer in which nothing moved, all asleep
      into.partial = true;
      into.changed.clear();
      into.sleep.asleep = static_cast<long long>(into.position.size()) - (one_awake ? 1 : 0);
    }
  }
  bool asleep = false;
  bool one_awake = false;  ///< asleep but for one particle, which stays where it is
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
    holding_ = false;
  }
  void hold(Tick from, Tick until) override {
    log_.push_back("fluid.hold@" + std::to_string(from) + "-" + std::to_string(until));
    holding_ = true;
  }
  void await_fields(Tick tick, GasState& into) override {
    log_.push_back("fluid.await@" + std::to_string(tick));
    into.held = holding_;  // as fluid_service answers a hold: Fields {held: true}
    for (Vec3& u : into.velocity) u = {0.0, steady ? 1.0 : 0.1 * static_cast<double>(tick), 0.0};
    if (drift_layer < 0) return;
    for (std::size_t c = 0; c < into.velocity.size(); ++c)
      if (static_cast<int>((c / kNx) % kNy) == drift_layer) into.velocity[c].y += 0.1 * static_cast<double>(tick);
  }
  static constexpr std::size_t kNx = 2, kNy = 4;  ///< the Rig's grid
  bool steady = false;  ///< a gas at 1 m/s from its first step on
  int drift_layer = -1;  ///< a layer of cells (j) whose gas speeds up by 0.1 m/s a tick
  std::vector<double> beta_cells;

 private:
  Calls& log_;
  bool holding_ = false;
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
    return make_scheme(name, SchemeParts{dem, &fluid, &interphase, {}});
  }
};

/// Steps of 10 ticks from state.tick to `end`, as the orchestrator takes them.
void steps_to(CouplingScheme& scheme, CouplerState& state, Tick end) {
  for (Tick t = state.tick; t < end; t += 10) {
    scheme.step(t + 10, false, state);
    state.tick = t + 10;
  }
}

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
  make_scheme("serial", SchemeParts{r.dem, &r.fluid, &interphase, {}})->step(10, false, r.state);
  ASSERT_EQ(r.dem.beta.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GT(r.dem.beta[i], 0.0);
    EXPECT_EQ(r.dem.force[i], Vec3{});  // no gradient, no gravity: no pressure force
  }
}

TEST(Schemes, DemOnlyAsksTheDemAloneAndPassesTheSpinRequest) {
  Rig r;
  make_scheme("dem_only", SchemeParts{r.dem, nullptr, nullptr, {}})->step(5, true, r.state);
  EXPECT_EQ(r.log, (Calls{"dem.advance@0-5+spin", "dem.await@5"}));
}

TEST(Schemes, TheGasIsHeldWhileItAndTheBedAreSteadyAndSolvedAgainAfterTheLongestHold) {
  // A sleeping bed (partial answers, nothing moved) in a gas that reaches 1 m/s in its
  // first step and stays there. The first two steps are solved (the first from still gas,
  // the second to see that the gas no longer changes); then the gas is held for up to
  // max_hold = 30 ticks, one step is solved to check it, and the hold resumes.
  for (const char* name : {"serial", "parallel"}) {
    Rig r;
    r.dem.asleep = true;
    r.fluid.steady = true;
    SchemeParts parts{r.dem, &r.fluid, &r.interphase, {}};
    parts.hold = {true, 1e-5, 30, 1e-4, r.grid, {}};
    const auto scheme = make_scheme(name, parts);
    std::vector<std::string> fluid_calls;
    std::vector<Vec3> solved_forces;
    for (Tick t = 0; t < 90; t += 10) {
      r.log.clear();
      scheme->step(t + 10, false, r.state);
      r.state.tick = t + 10;
      const bool held = std::find(r.log.begin(), r.log.end(),
                                  "fluid.hold@" + std::to_string(t) + "-" +
                                      std::to_string(t + 10)) != r.log.end();
      const bool solved = std::find(r.log.begin(), r.log.end(),
                                    "fluid.advance@" + std::to_string(t) + "-" +
                                        std::to_string(t + 10)) != r.log.end();
      ASSERT_NE(held, solved) << name << " at " << t;
      fluid_calls.push_back(held ? "hold" : "solve");
      // A held step sends the forces of the last solved one, bit for bit (nothing moved).
      if (held)
        EXPECT_EQ(r.dem.force, solved_forces) << name << " at " << t;
      else
        solved_forces = r.dem.force;
    }
    EXPECT_EQ(fluid_calls, (std::vector<std::string>{"solve", "solve", "hold", "hold", "hold",
                                                     "solve", "hold", "hold", "hold"}))
        << name;
    EXPECT_EQ(r.state.skipped.fluid_steps_held, 6u) << name;
  }
}

TEST(Schemes, QuietStepsSendNoMessageAndTheServicesCatchUpInOneAdvance) {
  // The sleeping bed and steady gas of the test above, with quiet steps: once a held step
  // has had nothing move (the third), the next held steps send nothing; the step that must
  // solve the gas again (max_hold) first brings both services over them with one hold and
  // one Advance, and so does catch_up at the end. The gas is held and solved at the same
  // steps as without quiet steps, and the forces are the same bits.
  for (const char* name : {"serial", "parallel"}) {
    Rig r;
    r.dem.asleep = true;
    r.fluid.steady = true;
    SchemeParts parts{r.dem, &r.fluid, &r.interphase, {}};
    parts.hold = {true, 1e-5, 30, 1e-4, r.grid, {}, true};
    const auto scheme = make_scheme(name, parts);
    std::vector<Calls> logs;
    for (Tick t = 0; t < 90; t += 10) {
      r.log.clear();
      scheme->step(t + 10, false, r.state);
      r.state.tick = t + 10;
      logs.push_back(r.log);
    }
    for (const int k : {3, 4, 7, 8}) EXPECT_TRUE(logs[static_cast<std::size_t>(k)].empty()) << name << " step " << k;
    for (const int k : {2, 6})
      EXPECT_NE(std::find(logs[static_cast<std::size_t>(k)].begin(), logs[static_cast<std::size_t>(k)].end(),
                          "fluid.hold@" + std::to_string(10 * k) + "-" + std::to_string(10 * k + 10)),
                logs[static_cast<std::size_t>(k)].end())
          << name << " step " << k;
    ASSERT_GE(logs[5].size(), 4u) << name;
    EXPECT_EQ(Calls(logs[5].begin(), logs[5].begin() + 4),
              (Calls{"fluid.hold@30-50", "dem.advance@30-50", "fluid.await@50", "dem.await@50"}))
        << name;
    EXPECT_NE(std::find(logs[5].begin(), logs[5].end(), "fluid.advance@50-60"), logs[5].end()) << name;
    EXPECT_EQ(r.state.skipped.fluid_steps_held, 6u) << name;
    EXPECT_EQ(r.state.quiet_steps, 4u) << name;
    EXPECT_EQ(r.state.behind_from, 70) << name;
    r.log.clear();
    scheme->catch_up(true, r.state);
    EXPECT_EQ(r.log, (Calls{"fluid.hold@70-90", "dem.advance@70-90+spin", "fluid.await@90", "dem.await@90"})) << name;
    EXPECT_EQ(r.state.behind_from, -1) << name;
    r.log.clear();
    scheme->catch_up(true, r.state);  // nothing left behind: nothing sent
    EXPECT_TRUE(r.log.empty()) << name;
    // One particle awake, though it did not move: it might, so every step is taken.
    Rig a;
    a.dem.asleep = a.dem.one_awake = true;
    a.fluid.steady = true;
    SchemeParts awake{a.dem, &a.fluid, &a.interphase, {}};
    awake.hold = parts.hold;
    steps_to(*make_scheme(name, awake), a.state, 90);
    EXPECT_EQ(a.state.quiet_steps, 0u) << name;
    EXPECT_EQ(a.state.skipped.fluid_steps_held, 6u) << name;
  }
}

TEST(Schemes, TheGasIsHeldWhileItChangesOnlyWhereNoParticleFeelsIt) {
  // A sleeping bed in a gas steady at 1 m/s but for one layer of cells, whose speed grows
  // every step. The top layer (centres at y = 7 cm) is beyond every particle's stencil:
  // the highest particle sits at y = 5 cm, on the centres of the layer below, so its
  // interpolated gas holds none of the top layer. The gas is held from the third step on,
  // as if the layer were steady. The layer at y = 5 cm is felt by that particle: every
  // step is solved. (The layer at 7 cm lies within one layer of a cell holding 1.4 %
  // solid; a rule over cells near the solid would count it.)
  for (const int layer : {3, 2}) {
    Rig r;
    r.dem.asleep = true;
    r.fluid.steady = true;
    r.fluid.drift_layer = layer;
    SchemeParts parts{r.dem, &r.fluid, &r.interphase, {}};
    parts.hold = {true, 1e-5, 1000, 1e-4, r.grid, {}};
    steps_to(*make_scheme("serial", parts), r.state, 60);
    EXPECT_EQ(r.state.skipped.fluid_steps_held, layer == 3 ? 4u : 0u) << "layer " << layer;
  }
}

TEST(Schemes, TheGasIsNotHeldWhileTheInflowChangesOrTheBedMoves) {
  Rig r;
  r.fluid.steady = true;
  SchemeParts parts{r.dem, &r.fluid, &r.interphase, {}};
  // A ramp from t = 3 ms on (tick 30 at 1e-4 s a tick): no hold once it starts.
  parts.hold = {
      true, 1e-5, 1000, 1e-4, r.grid, {{0.0, 1.0}, {0.003, 1.0}, {0.01, 2.0}}};
  r.dem.asleep = true;
  const auto scheme = make_scheme("serial", parts);
  std::vector<bool> held;
  for (Tick t = 0; t < 60; t += 10) {
    scheme->step(t + 10, false, r.state);
    r.state.tick = t + 10;
    held.push_back(r.state.skipped.fluid_steps_held > 0 && r.state.hold.held_since >= 0);
  }
  // Solved, solved (gas seen steady), held up to tick 30, then the ramp: solved from there.
  EXPECT_EQ(held, (std::vector<bool>{false, false, true, false, false, false}));
  // A bed that moves (full answers) is never held on.
  Rig m;
  m.fluid.steady = true;
  SchemeParts moving{m.dem, &m.fluid, &m.interphase, {}};
  moving.hold = {true, 1e-5, 1000, 1e-4, m.grid, {}};
  steps_to(*make_scheme("serial", moving), m.state, 50);
  EXPECT_EQ(m.state.skipped.fluid_steps_held, 0u);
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
  EXPECT_THROW(make_scheme("serial", SchemeParts{r.dem, nullptr, nullptr, {}}), InputError);
}

}  // namespace
}  // namespace cgc::coupler
