// The coupler's measurements (coupling/measure.hpp) on fields and particles whose answers
// are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "coupling/measure.hpp"

namespace cgc::coupling {
namespace {

const Grid kGrid{4, 10, 3, Vec3{0, 0, 0}, Vec3{0.2, 1.0, 0.3}};  // cells 5 x 10 x 10 cm

/// p = p0 - G y at every cell centre, plus a term that averages out over each plane.
std::vector<double> linear_pressure(double p0, double G) {
  std::vector<double> p(kGrid.cells());
  for (int k = 0; k < kGrid.nz; ++k)
    for (int j = 0; j < kGrid.ny; ++j)
      for (int i = 0; i < kGrid.nx; ++i) {
        const double y = (j + 0.5) * 0.1;
        p[kGrid.index(i, j, k)] = p0 - G * y + (i % 2 == 0 ? 3.0 : -3.0);  // nx even: sums to 0
      }
  return p;
}

TEST(Measure, PlanePressureIsExactForALinearField) {
  const std::vector<double> p = linear_pressure(100.0, 50.0);
  // Between centres (interpolated) and on a centre.
  EXPECT_NEAR(plane_pressure(kGrid, p, 0.37), 100.0 - 50.0 * 0.37, 1e-12);
  EXPECT_NEAR(plane_pressure(kGrid, p, 0.45), 100.0 - 50.0 * 0.45, 1e-12);
  // Below the first centre (y = 0.05) and above the last (0.95): the outer layer.
  EXPECT_NEAR(plane_pressure(kGrid, p, 0.01), 100.0 - 50.0 * 0.05, 1e-12);
  EXPECT_NEAR(plane_pressure(kGrid, p, 0.99), 100.0 - 50.0 * 0.95, 1e-12);
}

TEST(Measure, ProbeGradientIsPositiveWhenThePressureFallsUpwards) {
  const std::vector<double> p = linear_pressure(2000.0, 1234.5);
  EXPECT_NEAR(probe_pressure_gradient(kGrid, p, 0.2, 0.7), 1234.5, 1e-9);
  const std::vector<double> q = linear_pressure(0.0, -10.0);
  EXPECT_NEAR(probe_pressure_gradient(kGrid, q, 0.2, 0.7), -10.0, 1e-9);
}

TEST(Measure, DomainPressureDropIsBetweenTheOuterLayersOfCentres) {
  // The lowest centres at y = 0.05, the highest at 0.95; the horizontal term cancels.
  const std::vector<double> p = linear_pressure(2000.0, 1234.5);
  const double drop = 1234.5 * (0.95 - 0.05);
  EXPECT_NEAR(domain_pressure_drop(kGrid, p), drop, 1e-12 * drop);
  const std::vector<double> q = linear_pressure(0.0, -10.0);  // rising upwards: negative
  EXPECT_NEAR(domain_pressure_drop(kGrid, q), -10.0 * 0.9, 1e-12 * 9.0);
}

TEST(Measure, SlabPorosityCountsCentresInsideTheSlab) {
  // Slab 0.2 <= y < 0.4 over 0.2 x 0.3 m: volume 0.012 m^3.
  const std::vector<Vec3> x{{0.1, 0.25, 0.1}, {0.1, 0.2, 0.1}, {0.1, 0.4, 0.1}, {0.1, 0.1, 0.1}};
  const std::vector<double> v{0.001, 0.002, 0.004, 0.008};  // the first two count
  EXPECT_NEAR(slab_porosity(kGrid, x, v, 0.2, 0.4), 1.0 - 0.003 / 0.012, 1e-15);
  EXPECT_DOUBLE_EQ(slab_porosity(kGrid, x, v, 0.5, 0.6), 1.0);
}

TEST(Measure, SecondHalfStatistics) {
  const std::vector<double> t{0.0, 0.5, 1.0, 1.5, 2.0}, x{100, 100, 1, 2, 6};
  const std::vector<double> kept = second_half(t, x, 2.0);  // t >= 1
  ASSERT_EQ(kept, (std::vector<double>{1, 2, 6}));
  EXPECT_DOUBLE_EQ(mean(kept), 3.0);
  EXPECT_DOUBLE_EQ(sample_std(kept), std::sqrt((4.0 + 1.0 + 9.0) / 2.0));
  EXPECT_EQ(mean(std::vector<double>{}), 0.0);
  EXPECT_EQ(sample_std(std::vector<double>{5.0}), 0.0);
}

}  // namespace
}  // namespace cgc::coupling
