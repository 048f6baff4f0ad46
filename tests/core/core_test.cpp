// cgc_core: integer ticks, the model registry, the sphere formulas.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/lattice.hpp"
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

// A duration of more ticks than a 64-bit count holds (a coupling interval of 1e-300 s
// gave "-9223372036854775808 coupling steps") is refused, not wrapped; up to 2^62 counts.
TEST(Ticks, ACountBeyondSixtyFourBitsIsRefusedNotWrapped) {
  const TimeBase tiny{1e-300, 1};
  EXPECT_THROW(tiny.ticks(3.0), RunError);
  EXPECT_THROW((TimeBase{1e-4, 10}.ticks(std::nan(""))), RunError);
  EXPECT_EQ((TimeBase{1.0, 1}.ticks(0x1p61)), Tick{1} << 61);
  EXPECT_EQ((TimeBase{1e-4, 10}.ticks(-1.0)), -10000);
}

// A spacing far below the region's size saturates the lattice's capacity instead of
// overflowing the float-to-integer cast or wrapping the product of three axes.
TEST(Lattice, CapacityOfAHugeLatticeSaturatesAndAFillStillWorks) {
  LatticeSpec spec;
  spec.lo = {0.0, 0.0, 0.0};
  spec.hi = {1.0, 1.0, 1.0};
  spec.spacing = 1e-300;
  EXPECT_EQ(lattice_capacity(spec), std::size_t{1} << 63);
  spec.spacing = 1e-7;  // 10^7 per axis: 10^21 points, beyond 64 bits
  EXPECT_EQ(lattice_capacity(spec), std::size_t{1} << 63);
  spec.count = 5;
  const std::vector<Vec3> p = lattice_positions(spec, "particles.fill");
  ASSERT_EQ(p.size(), 5u);
  for (const Vec3& x : p)
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(x[k] >= 0.0 && x[k] <= 1.0) << x[k];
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
