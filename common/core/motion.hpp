#pragma once
// The rms speed of a set of particles: what both settle criteria measure (dem::settle and
// the coupler's run.settle_speed), in one place.
#include <cmath>
#include <cstddef>
#include <span>

#include "core/vec3.hpp"

namespace cgc {

/// sqrt(sum m_i |v_i|^2 / sum m_i) [m/s] over the particles' velocities `velocity` [m/s],
/// particle i of mass `mass(i)` [kg] (0 leaves it out: a particle that left the box); 0
/// when there is no mass. Translation only, on purpose: spin moves no grain, and the linear
/// law does not damp a grain's spin about the normal of its only contact (a grain alone on
/// the floor keeps spinning), so a measure with the spins in it could keep a bed at rest
/// from ever counting as settled.
template <class MassOf>
double rms_speed(std::span<const Vec3> velocity, MassOf&& mass) {
  double mv2 = 0.0, m = 0.0;
  for (std::size_t i = 0; i < velocity.size(); ++i) {
    const double mi = mass(i);
    mv2 += mi * dot(velocity[i], velocity[i]);
    m += mi;
  }
  return m > 0.0 ? std::sqrt(mv2 / m) : 0.0;
}

}  // namespace cgc
