#include "app/link_messages.hpp"

#include "app/guards.hpp"

#include <cmath>

#include "core/error.hpp"
#include "plumbing/arrays.hpp"

namespace cgc::coupler::messages {

namespace wire = cgcosim::wire;

void dem_setup(const Scene& scene, wire::DemSetup* d) {
  plumbing::to_wire(scene.dem.gravity, d->mutable_gravity());
  d->set_contact_law(scene.dem.contact_law);
  wire::ContactParams* c = d->mutable_contact();
  c->set_k_n(scene.dem.contact_k_n());
  c->set_restitution(scene.dem.restitution);
  c->set_friction(scene.dem.friction);
  c->set_k_t_ratio(scene.dem.k_t_ratio);
  c->set_damping_t_ratio(scene.dem.damping_t_ratio);
  plumbing::to_wire(scene.box_lo, d->mutable_box_lo());
  plumbing::to_wire(scene.box_hi, d->mutable_box_hi());
  for (bool w : scene.dem.walls) d->add_walls(w);
  d->set_threads(scene.dem.threads);
  d->set_coupling_interval(scene.coupling.interval);
  if (scene.coupling.adaptive) d->set_steps_multiple(1 << kIntervalLevels);
  d->set_time_step(scene.dem.time_step);
  d->set_time_step_fraction(scene.dem.time_step_fraction);
  d->set_skin(scene.dem.skin);
  d->set_frozen_rotation(!scene.dem.rotation);
  for (const auto& [k, v] : scene.dem.options) (*d->mutable_options())[k] = v;
  if (scene.run.skip.sleep) {
    const Scene::Run::Skip& z = scene.run.skip;
    wire::SleepSetup* sl = d->mutable_sleep();
    sl->set_enabled(true);
    sl->set_speed(z.sleep_speed);
    sl->set_force(z.sleep_force);
    sl->set_time(z.sleep_time);
    sl->set_wake_force(z.wake_force);
    sl->set_batch(z.sleep_batch);
  }
  const int n = static_cast<int>(scene.particles.size());
  for (auto* a : {d->mutable_position(), d->mutable_velocity(), d->mutable_angular_velocity()})
    a->Reserve(3 * n);
  d->mutable_radius()->Reserve(n);
  d->mutable_density()->Reserve(n);
  for (const ParticleSpec& p : scene.particles) {
    for (int k = 0; k < 3; ++k) d->add_position(p.position[k]);
    for (int k = 0; k < 3; ++k) d->add_velocity(p.velocity[k]);
    for (int k = 0; k < 3; ++k) d->add_angular_velocity(p.angular_velocity[k]);
    d->add_radius(0.5 * p.diameter);
    d->add_density(p.density);
  }
}

void fluid_setup(const Scene& scene, const TimeBase& time, wire::FluidSetup* f) {
  f->set_model(scene.fluid.model);
  f->set_nx(scene.fluid.cells[0]);
  f->set_ny(scene.fluid.cells[1]);
  f->set_nz(scene.fluid.cells[2]);
  plumbing::to_wire(scene.box_lo, f->mutable_box_lo());
  plumbing::to_wire(scene.box_hi, f->mutable_box_hi());
  f->set_gas_density(scene.gas.density);
  f->set_gas_viscosity(scene.gas.viscosity);
  if (scene.gas.inflow_schedule.empty()) {
    f->add_inflow_time(0.0);
    f->add_inflow_velocity(scene.gas.inflow_velocity);
  }
  for (const auto& [t, v] : scene.gas.inflow_schedule) {
    f->add_inflow_time(t);
    f->add_inflow_velocity(v);
  }
  f->set_threads(scene.fluid.threads);
  f->set_tick_seconds(time.dt);
  f->set_ticks_per_step(time.ticks_per_coupling);
  if (scene.fluid.model == "uniform") {
    plumbing::to_wire(scene.gas.velocity, f->mutable_uniform()->mutable_velocity());
  } else if (scene.fluid.model == "mac") {
    wire::MacOptions* m = f->mutable_mac();
    m->set_pressure_tolerance(scene.fluid.pressure_tolerance);
    m->set_max_iterations(scene.fluid.max_iterations);
    m->set_convection(scene.fluid.convection);
    m->set_explicit_exchange(!scene.fluid.implicit_exchange);
    auto wall = [](WallCondition w) {
      return w == WallCondition::kFreeSlip ? wire::WALL_FREE_SLIP : wire::WALL_NO_SLIP;
    };
    m->set_wall_x(wall(scene.fluid.wall_x));
    m->set_wall_z(wall(scene.fluid.wall_z));
    m->set_preconditioner(scene.fluid.preconditioner == Preconditioner::kJacobi
                              ? wire::PRECONDITIONER_JACOBI
                              : wire::PRECONDITIONER_MULTIGRID);
  }
  for (const auto& [k, v] : scene.fluid.options) (*f->mutable_options())[k] = v;
}

void take_state(const wire::State& s, std::size_t n, bool with_radii, const std::string& who,
                DemState& into) {
  into.steps_done = s.steps_done();
  into.compute_seconds = s.timing().compute_seconds();
  const wire::SleepCounts& z = s.sleep();
  into.sleep = {z.asleep(), z.particle_steps_slept(), z.sleeps(), z.wakes(), z.steps_all_asleep()};
  into.kinetic_energy = s.kinetic_energy();
  into.max_overlap_ratio = s.max_overlap_ratio();
  into.max_overlap_particle = s.max_overlap_particle();
  into.mean_contacts = s.mean_contacts();
  into.bed_height = s.bed_height();
  into.bulk_packing_fraction = s.bulk_packing_fraction();
  into.partial = s.partial();
  // changed_from_* hold as many entries as changed (a checkpoint reads them so): a whole
  // answer after a partial one must not leave the partial one's behind.
  into.changed.clear();
  into.changed_from_position.clear();
  into.changed_from_velocity.clear();
  // Particles that left through an open face (before the positions: a partial answer
  // returns early).
  into.newly_removed.assign(s.removed().begin(), s.removed().end());
  if (!into.newly_removed.empty()) into.removed.resize(n, 0);
  for (std::size_t k = 0; k < into.newly_removed.size(); ++k) {
    const std::uint32_t i = into.newly_removed[k];
    if (i >= n || (k > 0 && i <= into.newly_removed[k - 1]) || into.removed[i])
      throw RunError("State.removed from " + who + " must hold ascending ids below " + std::to_string(n) +
                     " of particles not removed before");
    into.removed[i] = 1;
  }
  // Those reported before (into.removed_total) and these must make the DEM's count.
  const long long count = into.removed_total + static_cast<long long>(into.newly_removed.size());
  into.removed_total = s.removed_total();
  into.removed_mass = s.removed_mass();
  if (into.removed_total != count || !(into.removed_mass >= 0.0))
    throw RunError("State.removed_total from " + who + " is " + std::to_string(into.removed_total) + ", but it has reported " +
                   std::to_string(count) + " particles removed");
  if (into.partial) {
    if (with_radii || into.position.size() != n)
      throw RunError("State.partial from " + who + " before any full State");
    const auto& ids = s.changed();
    into.changed.assign(ids.begin(), ids.end());
    const std::size_t m = into.changed.size();
    for (std::size_t k = 0; k < m; ++k)
      if (into.changed[k] >= n || (k > 0 && into.changed[k] <= into.changed[k - 1]))
        throw RunError("State.changed from " + who + " must hold ascending particle ids below " +
                       std::to_string(n));
    std::vector<Vec3> x, v;
    plumbing::read_vec3(s.position(), m, "State.position from " + who, x);
    plumbing::read_vec3(s.velocity(), m, "State.velocity from " + who, v);
    into.changed_from_position.resize(m);
    into.changed_from_velocity.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t i = into.changed[k];
      into.changed_from_position[k] = into.position[i];
      into.changed_from_velocity[k] = into.velocity[i];
      into.position[i] = x[k];
      into.velocity[i] = v[k];
    }
  } else {
    if (with_radii) plumbing::read_scalars(s.radius(), n, "State.radius from " + who, into.radius);
    plumbing::read_vec3(s.position(), n, "State.position from " + who, into.position);
    plumbing::read_vec3(s.velocity(), n, "State.velocity from " + who, into.velocity);
  }
  if (s.angular_velocity_size() > 0)  // every particle's, in a partial answer too
    plumbing::read_vec3(s.angular_velocity(), n, "State.angular_velocity from " + who,
                        into.angular_velocity);
}

void take_fields(const wire::Fields& f, std::size_t cells, const std::string& who, GasState& into) {
  into.held = f.held();
  into.compute_seconds = f.timing().compute_seconds();
  if (into.held) {  // a held gas: the fields as they were, no solve
    into.iterations = 0;
    into.residual = 0.0;
    return;
  }
  plumbing::read_vec3(f.velocity(), cells, "Fields.velocity from " + who, into.velocity);
  plumbing::read_scalars(f.pressure(), cells, "Fields.pressure from " + who, into.pressure);
  plumbing::read_vec3(f.pressure_gradient(), cells, "Fields.pressure_gradient from " + who,
                      into.pressure_gradient);
  into.iterations = f.iterations();
  into.residual = f.residual();
}

DemStep take_step(const wire::DemStep& s, double interval, const std::string& who) {
  const DemStep out{s.time_step(), s.ticks_per_step(), s.contact_time(), s.stable_time_step()};
  if (!(out.time_step > 0.0) || !std::isfinite(out.time_step) || out.ticks_per_step < 1 ||
      std::fabs(static_cast<double>(out.ticks_per_step) * out.time_step - interval) >
          1e-9 * interval)
    throw RunError(who + " chose a step of " + std::to_string(out.time_step) + " s x " +
                   std::to_string(out.ticks_per_step) +
                   " ticks, which is not the coupling interval of " + std::to_string(interval) +
                   " s");
  return out;
}

}  // namespace cgc::coupler::messages
