// The DEM time step: the default (a fraction of the shortest contact time) and the
// stability bound the solver refuses to exceed.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "core/spring_dashpot.hpp"
#include "dem/solver.hpp"

namespace cgc::dem {
namespace {

// Lightest particle mass [kg].
double lightest_mass(const std::vector<Particle>& particles, const char* who) {
  if (particles.empty()) throw InputError("particles", std::string(who) + " needs at least one particle");
  double m = std::numeric_limits<double>::infinity();
  for (const Particle& p : particles)
    m = std::min(m, p.density * 4.0 / 3.0 * std::numbers::pi * p.radius * p.radius * p.radius);
  return m;
}

}  // namespace

double stable_time_step(const ContactParams& c, const std::vector<Particle>& particles) {
  // Gershgorin: the stiffness matrix row of a particle touching Z others holds Z k on the
  // diagonal and Z entries of size k off it, so omega_max^2 <= 2 Z k / m.
  // The scheme of solver.cpp (velocity Verlet, dashpot fed the predicted velocity
  // v_n + dt a_n) on x'' = -omega^2 x - 2 zeta omega x' loses stability through the
  // eigenvalue -1 of its (x, v, a) map, at omega dt = 2 (sqrt(1 + 4 zeta^2) - 2 zeta)
  // (1.316 for e = 0.5; checked against the map's spectral radius numerically). With
  // tau = omega dt: the eigenvector of -1 has v = 0 (from the velocity update) and
  // x = -tau^2 a / 4 (from the position update), and the acceleration update then gives
  // tau^2 / 4 + 2 zeta tau - 1 = 0.
  // The closed form lives in core/spring_dashpot.hpp, shared with the coupler's choice
  // of the step.
  return cgc::stable_time_step(c.k_n, c.k_t_ratio, c.restitution, lightest_mass(particles, "stable_time_step"));
}

double default_time_step(const Params& params, const std::vector<Particle>& particles,
                         double fraction) {
  if (!(fraction > 0.0) || !(fraction <= 1.0)) {
    std::ostringstream m;
    m << "the time-step fraction of the contact time must be in (0, 1], got " << fraction;
    throw InputError("dem.time_step_fraction", m.str());
  }
  const double m = lightest_mass(particles, "default_time_step");
  return fraction * contact_time(params.contact, 0.5 * m);
}

}  // namespace cgc::dem
