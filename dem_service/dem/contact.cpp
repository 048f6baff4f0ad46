#include <cmath>
#include <numbers>

#include "dem/contact.hpp"

namespace cgc::dem {

double damping_ratio(double restitution) {
  const double le = std::log(restitution);
  return -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
}

double normal_damping(const ContactParams& c, double m_eff) {
  return 2.0 * damping_ratio(c.restitution) * std::sqrt(c.k_n * m_eff);
}

double contact_time(const ContactParams& c, double m_eff) {
  const double zeta = damping_ratio(c.restitution);
  const double omega0 = std::sqrt(c.k_n / m_eff);
  return std::numbers::pi / (omega0 * std::sqrt(1.0 - zeta * zeta));
}

}  // namespace cgc::dem
