// cgc_core: integer ticks, the model registry, the closed forms of the spring-dashpot.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "core/registry.hpp"
#include "core/spring_dashpot.hpp"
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

TEST(SpringDashpot, ContactTimeOfUndampedSpringIsHalfAPeriod) {
  // e = 1: no damping, t_c = pi sqrt(m/k).
  EXPECT_NEAR(contact_time(1e4, 1.0, 2e-6), std::numbers::pi * std::sqrt(2e-6 / 1e4), 1e-18);
  EXPECT_DOUBLE_EQ(damping_ratio(1.0), 0.0);
}

TEST(SpringDashpot, DampingRatioGivesTheRestitution) {
  // The damped oscillator's rebound: e = exp(-zeta pi / sqrt(1 - zeta^2)).
  for (double e : {0.1, 0.5, 0.9}) {
    const double z = damping_ratio(e);
    EXPECT_NEAR(std::exp(-z * std::numbers::pi / std::sqrt(1.0 - z * z)), e, 1e-14);
  }
}

}  // namespace
}  // namespace cgc
