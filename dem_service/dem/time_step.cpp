// The DEM time step: the contact time and stability bound of the chosen law, the default
// step (a fraction of the shortest contact time) and the step fitted to a coupling
// interval. The closed forms are the law's (linear_spring_dashpot.hpp for the default).
#include <cmath>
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

StepChoice choose_time_step(const Params& params, const std::vector<Particle>& particles,
                            double coupling_interval, double time_step, double fraction,
                            Tick steps_multiple) {
  // The same choice, numbers and messages as the coupler made it before (coupler/scene.cpp
  // time_base()). The coupler took the masses as density * pi / 6 * d^3; the lightest mass
  // here is the solver's density * 4/3 * pi * r^3, which may differ in the last bit. Only
  // the ceil() below sees that (the messages print 6 digits), and only when
  // interval / dt0 * (1 - 1e-12) falls within a rounding error of a whole number.
  const ContactLawEntry law = checked_law(params);
  if (!(coupling_interval > 0.0) || !std::isfinite(coupling_interval)) {
    std::ostringstream m;
    m << "must be > 0 s, got " << coupling_interval;
    throw InputError("coupling.interval", m.str());
  }
  if (!(time_step >= 0.0) || !std::isfinite(time_step)) {
    std::ostringstream m;
    m << "must be >= 0 s (0: a fraction of the contact time), got " << time_step;
    throw InputError("dem.time_step", m.str());
  }
  const double m_min = lightest_mass(particles, "choose_time_step");
  // The stiffest, lightest contact: two of the lightest particles (m_eff = m/2).
  StepChoice choice;
  choice.contact_time = law.contact_time(params.contact, 0.5 * m_min);
  choice.stable_step = law.stable_time_step(params.contact, particles);
  const double t_c = choice.contact_time, bound = choice.stable_step;
  std::ostringstream msg;
  msg.precision(6);
  if (time_step == 0.0) {
    if (!(fraction > 0.0) || !(fraction <= 1.0)) {
      msg << "the time-step fraction of the contact time must be in (0, 1], got " << fraction;
      throw InputError("dem.time_step_fraction", msg.str());
    }
    const double dt0 = fraction * t_c;
    if (dt0 > bound) {
      msg << fraction << " x t_c = " << dt0 << " s exceeds the stable step " << bound
          << " s of a dense packing; allowed up to " << bound / t_c;
      throw InputError("dem.time_step_fraction", msg.str());
    }
    choice.steps_per_interval =
        static_cast<Tick>(std::ceil(coupling_interval / dt0 * (1.0 - 1e-12)));
    if (steps_multiple > 1)
      choice.steps_per_interval = (choice.steps_per_interval + steps_multiple - 1) / steps_multiple * steps_multiple;
    choice.dt = coupling_interval / static_cast<double>(choice.steps_per_interval);
  } else {
    if (time_step > bound) {
      msg << time_step << " s exceeds the stable step of a dense packing, " << bound << " s ("
          << bound / t_c << " of the contact time t_c = " << t_c << " s)";
      throw InputError("dem.time_step", msg.str());
    }
    choice.dt = time_step;
    choice.steps_per_interval = whole_steps(coupling_interval, choice.dt, "coupling.interval");
    if (steps_multiple > 1 && choice.steps_per_interval % steps_multiple != 0) {
      msg << "coupling.interval / dem.time_step = " << choice.steps_per_interval << " steps, not a multiple of "
          << steps_multiple << " (an automatic interval halves it); give a dem.time_step that divides "
          << coupling_interval / static_cast<double>(steps_multiple) << " s";
      throw InputError("dem.time_step", msg.str());
    }
  }
  return choice;
}

}  // namespace cgc::dem
