#include "wire_setup.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "plumbing/arrays.hpp"

namespace cgc::dem_service {

namespace wire = cgcosim::wire;

SetupRequest read_setup(const wire::DemSetup& d) {
  if (!d.options().empty())
    throw InputError("dem.options." + d.options().begin()->first, "this DEM takes no such option");
  SetupRequest out;
  dem::Params& p = out.params;
  p.gravity = plumbing::from_wire(d.gravity());
  p.contact_law = d.contact_law();
  const wire::ContactParams& c = d.contact();
  p.contact.k_n = c.k_n();
  p.contact.restitution = c.restitution();
  p.contact.friction = c.friction();
  p.contact.k_t_ratio = c.k_t_ratio();
  p.contact.damping_t_ratio = c.damping_t_ratio();
  p.walls.lo = plumbing::from_wire(d.box_lo());
  p.walls.hi = plumbing::from_wire(d.box_hi());
  if (d.walls_size() != 6) throw RunError("DemSetup.walls must have 6 entries");
  for (int f = 0; f < 6; ++f) p.walls.enabled[f] = d.walls(f);
  p.walls.remove_leaving = true;  // the box is the domain: a face without a wall is open
  p.skin = d.skin();
  p.rotation = !d.frozen_rotation();
  p.threads = d.threads();
  if (d.has_sleep() && d.sleep().enabled()) {
    const wire::SleepSetup& z = d.sleep();
    p.sleep = {true, z.speed(), z.force(), z.time(), z.wake_force(), z.batch()};
  }

  const std::size_t n = static_cast<std::size_t>(d.radius_size());
  const auto x = plumbing::get_vec3(d.position(), n, "DemSetup.position");
  const auto v = plumbing::get_vec3(d.velocity(), n, "DemSetup.velocity");
  const auto w = plumbing::get_vec3(d.angular_velocity(), n, "DemSetup.angular_velocity");
  constexpr double kLargest = std::numeric_limits<double>::max();
  std::vector<double> r, rho;
  plumbing::read_scalars(d.radius(), n, "DemSetup.radius", r, {0.0, kLargest, true});
  plumbing::read_scalars(d.density(), n, "DemSetup.density", rho, {0.0, kLargest, true});
  for (int k = 0; k < 3; ++k)
    if (!(p.walls.hi[k] > p.walls.lo[k]) || !std::isfinite(p.walls.lo[k]) || !std::isfinite(p.walls.hi[k]))
      throw RunError("DemSetup.box_hi must exceed box_lo in every component, both finite");
  out.particles.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.particles[i] = {x[i], v[i], w[i], r[i], rho[i]};
  out.coupling_interval = d.coupling_interval();
  out.time_step = d.time_step();
  out.time_step_fraction = d.time_step_fraction();
  out.steps_multiple = std::max<Tick>(1, d.steps_multiple());
  return out;
}

void HeldForces::take(const wire::Forces& f, std::size_t n) {
  const bool drag = f.beta_size() > 0;
  if (f.partial()) {  // only the particles listed changed
    if (force.size() != n) throw RunError("a partial Forces before any full one");
    if (drag != !beta.empty()) throw RunError("a partial Forces must carry beta as the last full one did");
    const auto& ids = f.changed();
    const std::size_t m = static_cast<std::size_t>(ids.size());
    for (std::size_t k = 0; k < m; ++k)
      if (ids[static_cast<int>(k)] >= n || (k > 0 && ids[static_cast<int>(k)] <= ids[static_cast<int>(k - 1)]))
        throw RunError("Forces.changed must hold ascending particle ids below " + std::to_string(n));
    const std::vector<Vec3> fm = plumbing::get_vec3(f.force(), m, "Forces.force");
    std::vector<double> bm;
    std::vector<Vec3> um;
    if (drag) {
      bm = plumbing::get_scalars(f.beta(), m, "Forces.beta");
      um = plumbing::get_vec3(f.gas_velocity(), m, "Forces.gas_velocity");
    }
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t i = ids[static_cast<int>(k)];
      force[i] = fm[k];
      if (drag) {
        beta[i] = bm[k];
        gas_velocity[i] = um[k];
      }
    }
  } else {
    force = plumbing::get_vec3(f.force(), n, "Forces.force");
    beta.clear();
    gas_velocity.clear();
    if (drag) {
      beta = plumbing::get_scalars(f.beta(), n, "Forces.beta");
      gas_velocity = plumbing::get_vec3(f.gas_velocity(), n, "Forces.gas_velocity");
    }
  }
}

}  // namespace cgc::dem_service
