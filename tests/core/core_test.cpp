// cgc_core: integer ticks, the model registry, the sphere formulas.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/registry.hpp"
#include "core/sphere.hpp"
#include "core/ticks.hpp"

namespace cgc {
namespace {

TEST(Ticks, WholeStepsAcceptsExactMultiples) {
  EXPECT_EQ(whole_steps(1e-3, 1e-3 / 430.0, "coupling.interval"), 430);
  EXPECT_EQ(whole_steps(2e-3, 1e-5, "coupling.interval"), 200);
}

TEST(Ticks, WholeStepsRefusesFractionsAndNamesTheField) {
  try {
    whole_steps(1e-3, 3e-4, "coupling.interval");
    FAIL() << "3.33 steps accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "coupling.interval");
    EXPECT_NE(std::string(e.what()).find("3.333"), std::string::npos) << e.what();
  }
}

TEST(Ticks, TimeIsAProductNotASum) {
  // 10^7 steps of 1e-7 s: a running sum drifts by ~1e-10 s; tick * dt stays exact to the
  // rounding of one multiplication.
  const TimeBase tb{1e-7, 10};
  EXPECT_DOUBLE_EQ(tb.seconds(10'000'000), 1.0);
  EXPECT_EQ(tb.ticks(0.5), 5'000'000);
}

TEST(Registry, UnknownNameListsTheValidOnes) {
  Registry<int> r;
  r.add("alpha", [] { return 1; });
  r.add("beta", [] { return 2; });
  EXPECT_EQ(r.make("beta", "x.model"), 2);
  try {
    r.make("gamma", "x.model");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "x.model");
    EXPECT_NE(std::string(e.what()).find("alpha, beta"), std::string::npos) << e.what();
  }
}

TEST(Sphere, VolumeAndMassOfAUnitSphere) {
  EXPECT_NEAR(sphere_volume(1.0), 4.18879020478639, 1e-14);  // 4 pi / 3
  EXPECT_NEAR(sphere_mass(1000.0, 0.003), 1000.0 * 4.18879020478639 * 2.7e-8, 1e-15);
}

}  // namespace
}  // namespace cgc
