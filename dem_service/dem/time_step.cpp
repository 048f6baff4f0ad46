// The DEM time step: the contact time and stability bound of the chosen law and the
// default step (a fraction of the shortest contact time). The closed forms are the law's
// (linear_spring_dashpot.hpp for the default).
#include <sstream>

#include "core/error.hpp"
#include "dem/contact.hpp"
#include "dem/solver.hpp"

namespace cgc::dem {

double contact_time(const Params& params, double m_eff) {
  return contact_laws()
      .make(params.contact_law, "dem.contact_law")
      .contact_time(params.contact, m_eff);
}

double stable_time_step(const Params& params, const std::vector<Particle>& particles) {
  return contact_laws()
      .make(params.contact_law, "dem.contact_law")
      .stable_time_step(params.contact, particles);
}

double default_time_step(const Params& params, const std::vector<Particle>& particles,
                         double fraction) {
  if (!(fraction > 0.0) || !(fraction <= 1.0)) {
    std::ostringstream m;
    m << "the time-step fraction of the contact time must be in (0, 1], got " << fraction;
    throw InputError("dem.time_step_fraction", m.str());
  }
  const double m = lightest_mass(particles, "default_time_step");
  return fraction * contact_time(params, 0.5 * m);
}

}  // namespace cgc::dem
