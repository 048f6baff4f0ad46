// The checks every contact law relies on and the lightest mass its bounds start from
// (contact.hpp). The registry itself is in solver.cpp, where the passes compiled for each
// law live.
#include "dem/contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "core/sphere.hpp"

namespace cgc::dem {

ContactLawEntry checked_law(const Params& params) {
  const ContactLawEntry law = contact_laws().make(params.contact_law, "dem.contact_law");
  auto bad = [](const std::string& field, const std::string& what, double got) {
    std::ostringstream m;
    m << what << ", got " << got;
    throw InputError(field, m.str());
  };
  const ContactParams& c = params.contact;
  if (!(c.k_n > 0.0) || !std::isfinite(c.k_n)) bad("dem.stiffness", "must be > 0 N/m", c.k_n);
  if (!(c.restitution > 0.0 && c.restitution <= 1.0))
    bad("dem.restitution", "must be in (0, 1]", c.restitution);
  if (!(c.friction >= 0.0) || !std::isfinite(c.friction))
    bad("dem.friction", "must be >= 0", c.friction);
  if (!(c.k_t_ratio > 0.0) || !std::isfinite(c.k_t_ratio))
    bad("dem.tangential_stiffness_ratio", "must be > 0", c.k_t_ratio);
  if (!(c.damping_t_ratio >= 0.0) || !std::isfinite(c.damping_t_ratio))
    bad("dem.tangential_damping_ratio", "must be >= 0", c.damping_t_ratio);
  return law;
}

double lightest_mass(const std::vector<Particle>& particles, const char* who) {
  if (particles.empty())
    throw InputError("particles", std::string(who) + " needs at least one particle");
  double m = std::numeric_limits<double>::infinity();
  for (const Particle& p : particles)
    m = std::min(m, sphere_mass(p.density, p.radius));
  return m;
}

}  // namespace cgc::dem
