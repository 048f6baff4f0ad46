// cgc_core: integer ticks, the model registry, the sphere formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/bytes.hpp"
#include "core/error.hpp"
#include "core/lattice.hpp"
#include "core/motion.hpp"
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

// Checkpoint images (core/bytes.hpp): what goes in comes out bit for bit, in the order
// written; a short, padded or hostile image is a RunError, never a crash or an allocation
// of the size the image claims.
struct Sample {
  std::int64_t tick = 0;
  double x = 0.0;
  std::vector<Vec3> v;
  std::vector<bool> flags;
  std::string name;
};

template <typename IO, typename S>
void sample_image(IO& io, S& s) {
  io.item(s.tick, s.x, s.name);
  io.sized(3, "vectors", s.v);
  io.item(s.flags);
}

TEST(Motion, RmsSpeedIsMassWeightedAndLeavesMasslessParticlesOut) {
  // 1 kg at 3 m/s and 3 kg at 1 m/s: sqrt((9 + 3) / 4) = sqrt(3); a third particle of no
  // mass (one that left the box) moves nothing, however fast it was.
  const std::vector<Vec3> v = {{3, 0, 0}, {0, 0.6, -0.8}, {100, 100, 100}};
  const std::vector<double> m = {1.0, 3.0, 0.0};
  EXPECT_DOUBLE_EQ(rms_speed(v, [&](std::size_t i) { return m[i]; }), std::sqrt(3.0));
  EXPECT_EQ(rms_speed(v, [](std::size_t) { return 0.0; }), 0.0);
  EXPECT_EQ(rms_speed(std::vector<Vec3>{}, [](std::size_t) { return 1.0; }), 0.0);
}

TEST(Bytes, AnImageReadsBackBitForBit) {
  const Sample a{-7, std::nextafter(0.1, 1.0), {{1.0, -0.0, 3.5}, {4e-300, 5.0, 6.0}, {7.0, 8.0, -9.0}},
                 {true, false, true}, "dem_service 1"};
  ByteWriter w;
  sample_image(w, a);
  const std::string image = w.take();
  Sample b;
  ByteReader r(image, "the sample");
  sample_image(r, b);
  r.finish();
  EXPECT_EQ(b.tick, a.tick);
  EXPECT_EQ(std::memcmp(&b.x, &a.x, sizeof a.x), 0);
  ASSERT_EQ(b.v.size(), 3u);
  EXPECT_EQ(std::memcmp(b.v.data(), a.v.data(), 3 * sizeof(Vec3)), 0);  // -0.0 and denormals too
  EXPECT_EQ(b.flags, a.flags);
  EXPECT_EQ(b.name, a.name);
}

TEST(Bytes, AShortPaddedOrHostileImageIsRefused) {
  ByteWriter w;
  const Sample a{1, 2.0, {{}, {}, {}}, {true}, "x"};
  sample_image(w, a);
  const std::string image = w.take();
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, image.size() - 1}) {
    Sample b;
    ByteReader r(std::string_view(image).substr(0, cut), "the sample");
    EXPECT_THROW(sample_image(r, b), RunError) << "cut at " << cut;
  }
  {
    const std::string padded = image + "z";
    Sample b;
    ByteReader r(padded, "the sample");
    sample_image(r, b);
    EXPECT_THROW(r.finish(), RunError);
  }
  {
    // A vector claiming 2^60 elements in a 16-byte image: refused before any allocation.
    ByteWriter h;
    h.put(std::uint64_t{1} << 60);
    h.put(0.0);
    const std::string hostile = h.take();
    ByteReader r(hostile, "the hostile image");
    std::vector<double> v;
    EXPECT_THROW(r.get(v), RunError);
    EXPECT_TRUE(v.empty());
  }
  {
    // A vector of another length than the layout wants.
    ByteWriter h;
    h.put(std::vector<Vec3>(2));
    const std::string two = h.take();
    ByteReader r(two, "the image");
    std::vector<Vec3> v;
    EXPECT_THROW(r.sized(3, "vectors", v), RunError);
  }
}

}  // namespace
}  // namespace cgc
