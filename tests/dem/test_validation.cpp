// Set-up refusals name the scene keys (docs/SCENES.md), so that a user can find the value
// to fix: dem.stiffness rather than the solver's own name k_n.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::particle;

// The field of the InputError that constructing a solver with `change` applied throws,
// or "" when it does not throw.
std::string refused_field(const std::function<void(Params&, std::vector<Particle>&)>& change) {
  Params p = test::free_space();
  std::vector<Particle> ps = {particle({0, 0, 0}), particle({0.1, 0, 0})};
  p.dt = default_time_step(p, ps);
  change(p, ps);
  try {
    Solver s(p, ps);
  } catch (const InputError& e) {
    return e.field();
  }
  return "";
}

TEST(Validation, RefusalsNameTheSceneKeys) {
  EXPECT_EQ(refused_field([](Params&, std::vector<Particle>&) {}), "");
  EXPECT_EQ(refused_field([](Params& p, auto&) { p.contact.k_n = -1.0; }), "dem.stiffness");
  EXPECT_EQ(refused_field([](Params& p, auto&) { p.contact.restitution = 1.5; }),
            "dem.restitution");
  EXPECT_EQ(refused_field([](Params& p, auto&) { p.contact.friction = -0.1; }), "dem.friction");
  EXPECT_EQ(refused_field([](Params& p, auto&) { p.contact.k_t_ratio = 0.0; }),
            "dem.tangential_stiffness_ratio");
  EXPECT_EQ(refused_field([](Params& p, auto&) { p.contact.damping_t_ratio = -1.0; }),
            "dem.tangential_damping_ratio");
  EXPECT_EQ(refused_field([](Params& p, auto&) { p.skin = -1e-3; }), "dem.skin");
  EXPECT_EQ(refused_field([](Params& p, auto&) { p.threads = -1; }), "dem.threads");
  EXPECT_EQ(refused_field([](Params& p, auto&) { p.dt = 0.0; }), "dem.time_step");
  EXPECT_EQ(refused_field([](auto&, std::vector<Particle>& ps) { ps[1].radius = 0.0; }),
            "particles[1].radius");
  EXPECT_EQ(refused_field([](auto&, std::vector<Particle>& ps) { ps[0].density = -1.0; }),
            "particles[0].density");
  EXPECT_EQ(refused_field([](Params& p, auto&) {
              p.walls.enabled[0] = p.walls.enabled[1] = true;
              p.walls.lo = {0, -1, -1};
              p.walls.hi = {0.001, 1, 1};
            }),
            "dem.walls");
}

}  // namespace
}  // namespace cgc::dem
