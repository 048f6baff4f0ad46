// The closed forms of the linear spring-dashpot (PAPER.md §2) live in
// core/spring_dashpot.hpp, shared with the coupler; these are dem_core's names for them.
#include "core/spring_dashpot.hpp"
#include "dem/contact.hpp"

namespace cgc::dem {

double damping_ratio(double restitution) { return cgc::damping_ratio(restitution); }

double normal_damping(const ContactParams& c, double m_eff) {
  return cgc::damping_coefficient(c.k_n, c.restitution, m_eff);
}

double contact_time(const ContactParams& c, double m_eff) {
  return cgc::contact_time(c.k_n, c.restitution, m_eff);
}

}  // namespace cgc::dem
