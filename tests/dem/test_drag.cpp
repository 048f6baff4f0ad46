// External forces and the linearised drag F = f + beta (u - v), against the exact
// solution of m dv/dt = f + m g + beta (u - v).
#include <gtest/gtest.h>

#include <cmath>

#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::kRadius;
using test::particle;
using test::sphere_mass;

Params falling() {
  Params p = test::free_space();
  p.gravity = {0.0, -test::kG, 0.0};
  p.dt = 1e-5;
  return p;
}

TEST(ExternalForce, ConstantForceGivesExactUniformAcceleration) {
  // Velocity Verlet is exact for a constant force: x = x0 + v0 t + a t^2 / 2 to round-off
  // (bound 1e-12 m over 0.1 s).
  Params p = falling();
  Solver s(p, {particle({0, 0, 0}, {0.1, 0, 0})});
  const double m = sphere_mass(kRadius);
  const Vec3 f{2e-3, 0.0, -1e-3};
  s.set_external_forces({f});
  s.advance(10000);
  const double t = 10000 * p.dt;
  const Vec3 a = f / m + p.gravity;
  const Vec3 x = s.positions()[0];
  EXPECT_NEAR(x.x, 0.1 * t + 0.5 * a.x * t * t, 1e-12);
  EXPECT_NEAR(x.y, 0.5 * a.y * t * t, 1e-12);
  EXPECT_NEAR(x.z, 0.5 * a.z * t * t, 1e-12);
  // Held until the next call: switching it off leaves gravity alone.
  s.set_external_forces({Vec3{}});
  const Vec3 v0 = s.velocities()[0];
  s.advance(1000);
  EXPECT_NEAR(s.velocities()[0].x, v0.x, 1e-14);
  EXPECT_NEAR(s.velocities()[0].y, v0.y - test::kG * 1000 * p.dt, 1e-12);
}

TEST(ExternalForce, LinearisedDragRelaxesToTerminalVelocity) {
  // v(t) = v_inf + (v0 - v_inf) exp(-beta t / m), v_inf = u + (f + m g) / beta. The
  // trapezoidal drag update is second order: per step the decay factor is
  // (1 - h b) / (1 + h b) = exp(-2 h b) (1 + O((h b)^3)), h b = dt beta / 2m.
  // Two cases: a relaxation time of 1000 steps (3000 steps of relative error
  // ~(2 h b)^3 / 12 = 8e-11 on a term decayed to e^-3: 1e-8 of |v0 - v_inf|, bound 1e-7),
  // and a stiff one, beta dt / m = 20, that an explicit update would blow up (the
  // trapezoidal factor -9/11 per step still decays; only v -> v_inf is checked, to 1e-9).
  const double m = sphere_mass(kRadius);
  for (double steps_per_tau : {1000.0, 0.05}) {
    SCOPED_TRACE(testing::Message() << "tau / dt = " << steps_per_tau);
    Params p = falling();
    const double beta = m / (steps_per_tau * p.dt);
    const Vec3 u{0.2, 0.5, 0.0}, f{0.0, 0.0, 1e-4}, v0{-0.3, 0.0, 0.1};
    Solver s(p, {particle({0, 0, 0}, v0)});
    s.set_external_forces({f});
    s.set_linearised_drag({beta}, {u});
    const Vec3 v_inf = u + (f + m * p.gravity) / beta;
    const Tick steps = 3000;
    s.advance(steps);
    const double t = steps * p.dt;
    const Vec3 expected = v_inf + (v0 - v_inf) * std::exp(-beta * t / m);
    const Vec3 v = s.velocities()[0];
    const double tol = steps_per_tau > 1.0 ? 1e-7 * norm(v0 - v_inf) : 1e-9 * norm(v_inf);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(v[a], expected[a], tol);
  }
}

TEST(ExternalForce, DragSwitchedOffByEmptyArrays) {
  Params p = falling();
  Solver s(p, {particle({0, 0, 0})});
  s.set_linearised_drag({1.0}, {Vec3{1, 1, 1}});
  s.set_linearised_drag({}, {});
  s.advance(1000);
  // Free fall only: v = g t (to round-off), the drag would have pulled v towards u.
  EXPECT_NEAR(s.velocities()[0].x, 0.0, 1e-15);
  EXPECT_NEAR(s.velocities()[0].y, -test::kG * 1000 * p.dt, 1e-12);
}

}  // namespace
}  // namespace cgc::dem
