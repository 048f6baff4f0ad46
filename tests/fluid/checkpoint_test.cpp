// Checkpoints: a model restored from checkpoint() continues bit-identically (DESIGN.md:
// a resumed run matches an uninterrupted one), and a checkpoint that does not fit is
// refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "core/error.hpp"
#include "fluid_test_util.hpp"

namespace cgc::fluid {
namespace {

void set_exchange(const Grid& g, double t, Exchange& ex) {
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.index(i, j, k);
        const bool bed = j < 2 * g.ny / 3;
        ex.porosity[c] = bed ? 0.45 + 0.03 * std::sin(50.0 * t + 0.7 * i + 0.4 * j + 0.3 * k) : 1.0;
        ex.beta[c] = bed ? 1.3e3 : 0.0;
        ex.solid_velocity[c] = Vec3{0.0, bed ? 0.01 * std::cos(30.0 * t + j) : 0.0, 0.0};
      }
}

bool identical(const Fields& a, const Fields& b) {
  return std::memcmp(a.velocity.data(), b.velocity.data(), a.velocity.size() * sizeof(Vec3)) == 0 &&
         std::memcmp(a.pressure.data(), b.pressure.data(), a.pressure.size() * sizeof(double)) ==
             0 &&
         std::memcmp(a.pressure_gradient.data(), b.pressure_gradient.data(),
                     a.pressure_gradient.size() * sizeof(Vec3)) == 0;
}

void check_resume(const std::string& name) {
  const fluid::Setup s = test_util::paper_box(6, 0.5);
  Exchange ex = test_util::bed_exchange(s.grid, 0.45, 1.3e3, 0.2);
  auto whole = make_model(name, s);
  std::unique_ptr<Model> resumed;
  const double dt = 1e-3;
  double t = 0.0;
  for (int n = 0; n < 8; ++n, t += dt) {
    set_exchange(s.grid, t + dt, ex);
    whole->advance(t, dt, ex);
    if (n == 3) {
      resumed = make_model(name, s);
      resumed->restore(whole->checkpoint());
      EXPECT_TRUE(identical(whole->fields(), resumed->fields())) << name;
    } else if (n > 3) {
      resumed->advance(t, dt, ex);
    }
  }
  EXPECT_TRUE(identical(whole->fields(), resumed->fields())) << name;
}

TEST(FluidCheckpoint, MacResumesBitIdentically) {
  check_resume("mac");
}
TEST(FluidCheckpoint, PlugFlowResumesBitIdentically) {
  check_resume("plug_flow");
}

TEST(FluidCheckpoint, CheckpointOfAnotherGridIsRefused) {
  const auto small = make_model("mac", test_util::paper_box(4, 0.5));
  const auto big = make_model("mac", test_util::paper_box(6, 0.5));
  EXPECT_THROW(big->restore(small->checkpoint()), RunError);
  const auto plug = make_model("plug_flow", test_util::paper_box(6, 0.5));
  EXPECT_THROW(plug->restore(small->checkpoint()), RunError);
  const auto uniform = make_model("uniform", test_util::paper_box(4, 0.5));
  EXPECT_TRUE(uniform->checkpoint().empty());
  EXPECT_NO_THROW(uniform->restore({}));
  EXPECT_THROW(uniform->restore({1.0}), RunError);
}

}  // namespace
}  // namespace cgc::fluid
