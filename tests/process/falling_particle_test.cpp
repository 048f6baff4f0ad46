// The falling-particle scene through the three real processes: a resolved 2 mm sphere and
// a 6 mm coarse sphere standing for 2 mm ones (s = 3) both reach the terminal velocity of
// a 2 mm sphere, and follow v(t) of the single-sphere equation of motion.
//
// The reference is computed here, independently of the code under test: the drag force
// on a sphere of diameter d with slip v is F = 1/2 C_d0(Re) rho_g (pi d^2/4) v^2 with
// Dalla Valle's C_d0 = (0.63 + 4.8/sqrt(Re))^2, Re = rho_g d v / eta; with buoyancy the
// motion (downward positive) is dv/dt = g (1 - rho_g/rho_s) - 3 rho_g C_d0 v^2 / (4 rho_s d).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "plumbing/h5.hpp"
#include "process.hpp"

namespace cgc::test {
namespace {

constexpr double kRhoS = 1000.0, kRhoG = 1.2, kEta = 1.8e-5, kD = 0.002, kG = 9.81;

double acceleration(double v) {
  const double re = kRhoG * kD * std::max(v, 1e-300) / kEta;
  const double cd = std::pow(0.63 + 4.8 / std::sqrt(re), 2);
  return kG * (1.0 - kRhoG / kRhoS) - 3.0 * kRhoG * cd * v * v / (4.0 * kRhoS * kD);
}

double terminal_velocity() {  // bisection on acceleration(v) = 0
  double lo = 1e-6, hi = 100.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (acceleration(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// v(t) by classical RK4 with h = 1e-5 s (error ~h^4, far below the 1% asserted).
std::vector<double> ode_velocity(const std::vector<double>& times) {
  std::vector<double> out;
  double t = 0.0, v = 0.0;
  const double h = 1e-5;
  for (double target : times) {
    while (t + h <= target + 1e-15) {
      const double k1 = acceleration(v), k2 = acceleration(v + 0.5 * h * k1),
                   k3 = acceleration(v + 0.5 * h * k2), k4 = acceleration(v + h * k3);
      v += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
      t += h;
    }
    const double rest = target - t;  // one partial Euler step to land on the sample time
    out.push_back(v + rest * acceleration(v));
  }
  return out;
}

void check_falling(const std::string& name, const std::string& sets) {
  const std::string dir = fresh_dir(name);
  const Finished f = run_command(run_script() + " " + scene_path("falling_particle.yaml") + " --out " + dir + sets, 600);
  ASSERT_EQ(f.status, 0) << f.output;

  const std::string h5 = dir + "/run.h5";
  const auto time = plumbing::read_dataset(h5, "/series/time", "run.h5").values;
  const auto fine = plumbing::read_dataset(h5, "/series/particle_0/velocity", "run.h5").values;
  const auto coarse = plumbing::read_dataset(h5, "/series/particle_1/velocity", "run.h5").values;
  ASSERT_GT(time.size(), 100u);
  ASSERT_EQ(fine.size(), 3 * time.size());
  ASSERT_EQ(coarse.size(), 3 * time.size());
  ASSERT_GE(time.back(), 2.9);  // long enough: v/v_t > 0.999 after 2.5 s

  const double vt = terminal_velocity();
  const double v_fine = -fine[3 * (time.size() - 1) + 1], v_coarse = -coarse[3 * (time.size() - 1) + 1];
  testing::Test::RecordProperty("terminal_velocity_analytic", std::to_string(vt));
  testing::Test::RecordProperty("terminal_velocity_fine", std::to_string(v_fine));
  testing::Test::RecordProperty("terminal_velocity_coarse", std::to_string(v_coarse));
  // The bound: both within 0.5% of the analytic terminal velocity (~5.8 m/s).
  EXPECT_NEAR(v_fine, vt, 0.005 * vt);
  EXPECT_NEAR(v_coarse, vt, 0.005 * vt);
  // Coarse and fine obey the same equation exactly (PAPER.md §1); the coupler evaluates
  // them in the same floating-point operations up to the area scaling, so they agree far
  // below the 0.5% bound.
  EXPECT_NEAR(v_fine, v_coarse, 0.005 * vt);

  // v(t) against the ODE within 1%, from t = 0.05 s (before that v is tiny and a relative
  // error says nothing; the absolute gap is checked from the start).
  const std::vector<double> ref = ode_velocity(time);
  double worst = 0.0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    for (const auto* series : {&fine, &coarse}) {
      const double v = -(*series)[3 * i + 1];
      EXPECT_NEAR(v, ref[i], 0.01 * vt) << "t = " << time[i];
      if (time[i] >= 0.05) {
        ASSERT_NEAR(v, ref[i], 0.01 * ref[i]) << "t = " << time[i];
        worst = std::max(worst, std::abs(v - ref[i]) / ref[i]);
      }
    }
  }
  testing::Test::RecordProperty("worst_relative_error_vs_ode", std::to_string(worst));
  // No sideways motion in still gas.
  EXPECT_EQ(fine[3 * (time.size() - 1)], 0.0);
  EXPECT_EQ(coarse[3 * (time.size() - 1) + 2], 0.0);

  const std::string summary = read_file(dir + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"ok\""), std::string::npos) << summary;
  for (const char* key : {"wall_seconds", "sim_seconds", "particles", "dem_steps", "particle_steps_per_second", "wall_share"})
    EXPECT_NE(summary.find(std::string("\"") + key + "\""), std::string::npos) << key;
}

TEST(FallingParticle, FineAndCoarseReachTheAnalyticTerminalVelocity) { check_falling("falling_particle", ""); }

// The same with the drag linearised: the DEM re-evaluates beta_i (u - v) at every substep
// with beta_i from the start of the coupling interval (DESIGN.md step 5).
TEST(FallingParticle, SameWithTheDragReevaluatedEverySubstep) {
  check_falling("falling_particle_linearised", " --set coupling.linearised_drag=true");
}

}  // namespace
}  // namespace cgc::test
