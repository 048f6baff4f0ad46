#include "dem/solver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace cgc::dem {

double contact_time(const ContactParams& c, double m_eff) {
  const double le = std::log(c.restitution);
  const double zeta = -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
  const double omega0 = std::sqrt(c.k_n / m_eff);
  return std::numbers::pi / (omega0 * std::sqrt(1.0 - zeta * zeta));
}

Solver::Solver(const Params& params, std::vector<Particle> particles)
    : params_(params), n_(particles.size()) {
  CGC_ASSERT(params_.dt > 0.0, "DEM time step must be positive");
  x_.resize(n_); v_.resize(n_); w_.resize(n_); f_ext_.assign(n_, Vec3{});
  r_.resize(n_); m_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    const Particle& p = particles[i];
    x_[i] = p.position; v_[i] = p.velocity; w_[i] = p.angular_velocity; r_[i] = p.radius;
    m_[i] = p.density * 4.0 / 3.0 * std::numbers::pi * p.radius * p.radius * p.radius;
  }
}

void Solver::set_external_forces(const std::vector<Vec3>& force) {
  CGC_ASSERT(force.size() == n_, "external force array has the wrong size");
  f_ext_ = force;
}

void Solver::advance(Tick steps) {
  // Free flight under gravity and the external force (contacts come with issue 3).
  const double dt = params_.dt;
  for (Tick s = 0; s < steps; ++s) {
    for (std::size_t i = 0; i < n_; ++i) {
      const Vec3 a = params_.gravity + f_ext_[i] / m_[i];
      v_[i] += a * dt;
      x_[i] += v_[i] * dt;
    }
  }
  steps_ += steps;
}

std::vector<Vec3> Solver::positions() const { return x_; }
std::vector<Vec3> Solver::velocities() const { return v_; }
std::vector<double> Solver::radii() const { return r_; }

Diagnostics Solver::diagnostics() const {
  Diagnostics d;
  for (std::size_t i = 0; i < n_; ++i) {
    d.kinetic_energy += 0.5 * m_[i] * dot(v_[i], v_[i]);
    d.bed_height = std::max(d.bed_height, x_[i].y + r_[i]);
  }
  return d;
}

}  // namespace cgc::dem
