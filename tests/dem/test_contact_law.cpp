// The registry of contact laws (Params::contact_law) and the closed forms of the default
// law, the linear spring-dashpot, against their textbook formulas.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "dem/contact.hpp"
#include "dem/linear_spring_dashpot.hpp"
#include "dem/solver.hpp"
#include "dem_test_util.hpp"

namespace cgc::dem {
namespace {

using test::analytic_contact_time;
using test::particle;
using test::sphere_mass;

std::vector<Particle> two_grains() {
  return {particle({0, 0, 0}), particle({0.1, 0, 0})};
}

TEST(ContactLaws, TheDefaultLawIsListed) {
  const Params p;
  EXPECT_EQ(p.contact_law, "linear_spring_dashpot");
  const std::vector<std::string> names = contact_laws().names();
  EXPECT_NE(std::find(names.begin(), names.end(), p.contact_law), names.end());
  // Its entry is the law's own functions.
  const ContactLawEntry law = contact_laws().make(p.contact_law, "dem.contact_law");
  EXPECT_EQ(law.contact_time(p.contact, 1e-4), LinearSpringDashpot::contact_time(p.contact, 1e-4));
  EXPECT_EQ(law.stable_time_step(p.contact, two_grains()),
            LinearSpringDashpot::stable_time_step(p.contact, two_grains()));
  EXPECT_EQ(stable_time_step(p, two_grains()),
            LinearSpringDashpot::stable_time_step(p.contact, two_grains()));
}

// The field and message of the InputError that `f` throws ("" if none).
template <typename F>
std::pair<std::string, std::string> refusal(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return {e.field(), e.what()};
  }
  return {};
}

TEST(ContactLaws, AnUnknownNameIsRefusedListingTheValidOnes) {
  Params p = test::free_space();
  p.dt = default_time_step(p, two_grains());
  p.contact_law = "hertz_mindlim";
  const std::pair<std::string, std::string> refusals[] = {
      refusal([&] { Solver s(p, two_grains()); }),
      refusal([&] { choose_time_step(p, two_grains(), 1e-3, 0.0, 0.05); }),
      refusal([&] { stable_time_step(p, two_grains()); }),
      refusal([&] { default_time_step(p, two_grains()); })};
  for (const auto& [field, what] : refusals) {
    EXPECT_EQ(field, "dem.contact_law");
    EXPECT_NE(what.find("'hertz_mindlim'"), std::string::npos) << what;
    EXPECT_NE(what.find(contact_laws().joined_names()), std::string::npos) << what;
    EXPECT_NE(what.find("linear_spring_dashpot"), std::string::npos) << what;
  }
}

TEST(LinearSpringDashpot, ContactTimeOfAnUndampedSpringIsHalfAPeriod) {
  // e = 1: no damping, t_c = pi sqrt(m/k).
  ContactParams c;
  c.restitution = 1.0;
  EXPECT_NEAR(LinearSpringDashpot::contact_time(c, 2e-6), std::numbers::pi * std::sqrt(2e-6 / 1e4),
              1e-18);
  EXPECT_DOUBLE_EQ(LinearSpringDashpot::damping_ratio(1.0), 0.0);
}

TEST(LinearSpringDashpot, DampingRatioGivesTheRestitution) {
  // The damped oscillator's rebound: e = exp(-zeta pi / sqrt(1 - zeta^2)).
  for (double e : {0.1, 0.5, 0.9}) {
    const double z = LinearSpringDashpot::damping_ratio(e);
    EXPECT_NEAR(std::exp(-z * std::numbers::pi / std::sqrt(1.0 - z * z)), e, 1e-14);
  }
}

TEST(LinearSpringDashpot, ClosedFormsMatchTheDampedOscillator) {
  ContactParams c;
  const double m_eff = sphere_mass(3e-3) / 2;
  const double zeta = LinearSpringDashpot::damping_ratio(c.restitution);
  EXPECT_NEAR(LinearSpringDashpot::contact_time(c, m_eff),
              analytic_contact_time(c.k_n, c.restitution, m_eff), 1e-15);
  EXPECT_NEAR(LinearSpringDashpot::damping_coefficient(c, m_eff),
              2.0 * zeta * std::sqrt(c.k_n * m_eff), 1e-15);
  // The per-contact damping the solver caches is the same C_n.
  const LinearSpringDashpot law = LinearSpringDashpot::from(c);
  EXPECT_NEAR(law.pair(m_eff, 1.5e-3).c_n, LinearSpringDashpot::damping_coefficient(c, m_eff),
              1e-15);
  EXPECT_EQ(law.k_t, c.k_t_ratio * c.k_n);
}

TEST(LinearSpringDashpot, KernelGivesSpringDashpotAndCoulombBound) {
  ContactParams c;
  const LinearSpringDashpot law = LinearSpringDashpot::from(c);
  const LinearSpringDashpot::Pair pair = law.pair(1e-4, 1.5e-3);
  const Vec3 n{1, 0, 0};
  // Head-on, approaching at 0.1 m/s: F = (k_n delta + C_n 0.1) n, no tangential part.
  Vec3 xi{};
  const ContactForce f = law.force(pair, n, 1e-5, {-0.1, 0, 0}, {-0.1, 0, 0}, xi, 1e-5);
  EXPECT_DOUBLE_EQ(f.total.x, c.k_n * 1e-5 + pair.c_n * 0.1);
  EXPECT_EQ(f.tangential.x, 0.0);
  EXPECT_EQ(xi.x, 0.0);
  EXPECT_DOUBLE_EQ(law.elastic_energy(pair, 1e-5, xi), 0.5 * c.k_n * 1e-10);
  // Sliding fast along y: the tangential force is mu |F_n|, against the motion, and the
  // spring is reset to the length that gives it.
  Vec3 xi2{};
  const ContactForce g = law.force(pair, n, 1e-5, {0, 1.0, 0}, {0, 1.0, 0}, xi2, 1e-3);
  EXPECT_DOUBLE_EQ(g.tangential.y, -c.friction * c.k_n * 1e-5);
  EXPECT_DOUBLE_EQ(-law.k_t * xi2.y - c.damping_t_ratio * pair.c_n * 1.0, g.tangential.y);
}

// The kernel is written without branches, for the solver's vectorised loop over a batch of
// contacts. Here the law of PAPER.md §2 with its branches, as written before that: each
// case taken by its own branch (a new spring, a contact turning a little and a lot, a
// spring along the normal, sticking and sliding) gives the same bits.
TEST(LinearSpringDashpot, TheKernelWithoutBranchesIsTheBranchedLawBitForBit) {
  ContactParams c;
  c.friction = 0.3;
  const LinearSpringDashpot law = LinearSpringDashpot::from(c);
  const LinearSpringDashpot::Pair pair = law.pair(1.2e-4, 1.5e-3);
  auto branched = [&](const Vec3& n, double delta, const Vec3& v_rel, const Vec3& v_move, Vec3& xi,
                      double dt) {
    const double vn = dot(v_rel, n);
    const double fn = c.k_n * delta - pair.c_n * vn;
    const Vec3 vt = v_rel - vn * n;
    const double xi2_old = dot(xi, xi);
    if (xi2_old > 0.0) {
      const double xn = dot(xi, n);
      xi -= xn * n;
      const double q = xn * xn / xi2_old;
      if (q < 1e-5) {
        xi *= 1.0 + q * (0.5 + 0.375 * q);
      } else {
        const double xi2_new = dot(xi, xi);
        if (xi2_new > 0.0) xi *= std::sqrt(xi2_old / xi2_new);
      }
    }
    xi += (v_move - dot(v_move, n) * n) * dt;
    const double c_t = c.damping_t_ratio * pair.c_n;
    const double k_t = c.k_t_ratio * c.k_n;
    Vec3 ft = -k_t * xi - c_t * vt;
    const double ft2 = dot(ft, ft);
    const double limit = c.friction * std::fabs(fn);
    if (ft2 > limit * limit) {
      ft *= limit / std::sqrt(ft2);
      xi = (ft + c_t * vt) * (-1.0 / k_t);
    }
    return ContactForce{fn * n + ft, ft};
  };
  const double s = 1.0 / std::sqrt(3.0);
  const Vec3 n{s, s, -s};
  struct Case {
    const char* what;
    Vec3 xi, v_rel;
  };
  const Case cases[] = {
      {"new spring", {}, {1e-3, -2e-3, 5e-4}},
      {"a little turned, sticking", {1e-8, -0.999e-8, 0.0}, {1e-4, 0.0, 1e-4}},
      {"turned by 0.3 rad", {1e-7, 0.0, 1e-7 * std::tan(0.3) + 1e-7}, {1e-4, 0.0, 1e-4}},
      {"along the normal", {1e-7 * s, 1e-7 * s, -1e-7 * s}, {0.0, 0.0, 0.0}},
      {"sliding", {2e-6, -1e-6, 1e-6}, {0.5, -0.3, 0.1}},
      {"sliding from rest", {}, {2.0, 1.0, 0.0}},
  };
  for (const Case& k : cases) {
    Vec3 xi_a = k.xi, xi_b = k.xi;
    const Vec3 v_move = 0.9 * k.v_rel;
    const ContactForce a = law.force(pair, n, 2e-5, k.v_rel, v_move, xi_a, 1e-5);
    const ContactForce b = branched(n, 2e-5, k.v_rel, v_move, xi_b, 1e-5);
    EXPECT_EQ(a.total, b.total) << k.what;
    EXPECT_EQ(a.tangential, b.tangential) << k.what;
    EXPECT_EQ(xi_a, xi_b) << k.what;
    EXPECT_TRUE(finite(a.total) && finite(xi_a)) << k.what;
  }
}

}  // namespace
}  // namespace cgc::dem
