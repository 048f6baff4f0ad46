#include "service.hpp"

#include <omp.h>

#include <cmath>
#include <limits>

#include "core/bytes.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "dem/bed.hpp"
#include "dem/contact.hpp"
#include "plumbing/arrays.hpp"

namespace cgc::dem_service {

namespace wire = cgcosim::wire;
using plumbing::Envelope;

std::string DemService::program() const { return "dem_service 0.1.0"; }

std::vector<std::string> DemService::capabilities() const {
  std::vector<std::string> out;
  for (const std::string& name : dem::contact_laws().names()) out.push_back("contact:" + name);
  return out;
}

void DemService::setup(const wire::Setup& s, plumbing::Reply& answer) {
  if (!s.has_dem()) throw RunError("Setup for dem_service carries no DemSetup");
  const wire::DemSetup& d = s.dem();
  if (d.threads() > 0) omp_set_num_threads(d.threads());
  if (!d.options().empty())
    throw InputError("dem.options." + d.options().begin()->first, "dem_service takes no such option");

  dem::Params p;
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
  p.skin = d.skin();
  p.rotation = !d.frozen_rotation();
  p.threads = d.threads();
  if (d.has_sleep() && d.sleep().enabled()) {
    const wire::SleepSetup& z = d.sleep();
    p.sleep = {true, z.speed(), z.force(), z.time(), z.wake_force()};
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
  std::vector<dem::Particle> particles(n);
  for (std::size_t i = 0; i < n; ++i) particles[i] = {x[i], v[i], w[i], r[i], rho[i]};

  // This DEM's own step for its law and these particles, fitted to the coupling interval.
  const dem::StepChoice step =
      dem::choose_time_step(p, particles, d.coupling_interval(), d.time_step(), d.time_step_fraction(),
                            std::max<Tick>(1, d.steps_multiple()));
  p.dt = step.dt;
  solver_ = std::make_unique<dem::Solver>(p, std::move(particles));
  log::info(n, " particles, law ", p.contact_law, ", dt = ", p.dt, " s (", step.steps_per_interval,
            " per coupling interval; t_c = ", step.contact_time, " s, stable up to ", step.stable_step, " s), ",
            omp_get_max_threads(), " threads");
  fill_state(answer, true, false, false);
  wire::DemStep* out = answer.envelope.mutable_state()->mutable_step();
  out->set_time_step(step.dt);
  out->set_ticks_per_step(step.steps_per_interval);
  out->set_contact_time(step.contact_time);
  out->set_stable_time_step(step.stable_step);
}

void DemService::accept(const Envelope& data) {
  if (!data.has_forces()) throw RunError("dem_service takes Forces, got " + plumbing::body_name(data));
  const cgcosim::wire::Forces& f = data.forces();
  const std::size_t n = solver_->size();
  const bool drag = f.beta_size() > 0;
  if (f.partial()) {  // only the particles listed changed
    if (force_.size() != n) throw RunError("a partial Forces before any full one");
    if (drag != !beta_.empty()) throw RunError("a partial Forces must carry beta as the last full one did");
    const auto& ids = f.changed();
    const std::size_t m = static_cast<std::size_t>(ids.size());
    for (std::size_t k = 0; k < m; ++k)
      if (ids[static_cast<int>(k)] >= n || (k > 0 && ids[static_cast<int>(k)] <= ids[static_cast<int>(k - 1)]))
        throw RunError("Forces.changed must hold ascending particle ids below " + std::to_string(n));
    const std::vector<Vec3> force = plumbing::get_vec3(f.force(), m, "Forces.force");
    std::vector<double> beta;
    std::vector<Vec3> u;
    if (drag) {
      beta = plumbing::get_scalars(f.beta(), m, "Forces.beta");
      u = plumbing::get_vec3(f.gas_velocity(), m, "Forces.gas_velocity");
    }
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t i = ids[static_cast<int>(k)];
      force_[i] = force[k];
      if (drag) {
        beta_[i] = beta[k];
        gas_velocity_[i] = u[k];
      }
    }
  } else {
    force_ = plumbing::get_vec3(f.force(), n, "Forces.force");
    beta_.clear();
    gas_velocity_.clear();
    if (drag) {
      beta_ = plumbing::get_scalars(f.beta(), n, "Forces.beta");
      gas_velocity_ = plumbing::get_vec3(f.gas_velocity(), n, "Forces.gas_velocity");
    }
  }
  solver_->set_external_forces(force_);
  solver_->set_linearised_drag(beta_, gas_velocity_);
}

void DemService::advance(Tick from, const wire::Advance& request, plumbing::Reply& answer) {
  solver_->advance(request.until_tick() - from);
  fill_state(answer, false, request.with_angular_velocity(), true);
}

std::string DemService::checkpoint() const {
  ByteWriter o;
  o.put(solver_->save());
  o.put(sent_revision_);
  for (const auto* a : {&position_, &velocity_, &force_, &gas_velocity_}) o.put(*a);
  o.put(radius_);
  o.put(beta_);
  return o.take();
}

void DemService::restore(std::string_view image, plumbing::Reply& answer) {
  ByteReader in(image, "the dem_service checkpoint");
  std::string solver;
  in.get(solver);
  solver_->restore(solver);
  in.get(sent_revision_);
  const std::size_t n = solver_->size();
  for (auto* a : {&position_, &velocity_}) in.get(*a, n, "particles");
  in.get(force_);
  in.get(gas_velocity_);
  in.get(radius_, n, "radii");
  in.get(beta_);
  in.finish();
  if (!(force_.empty() || force_.size() == n) || !(beta_.empty() || beta_.size() == n) ||
      gas_velocity_.size() != beta_.size())
    throw RunError("the dem_service checkpoint holds forces of another size");
  fill_state(answer, false, false, false);
}

void DemService::fill_state(plumbing::Reply& answer, bool with_radii, bool with_angular_velocity,
                            bool may_be_partial) {
  wire::State* st = answer.envelope.mutable_state();
  st->set_steps_done(solver_->steps_done());
  if (solver_->params().sleep.enabled) {
    const dem::SleepStats z = solver_->sleep_stats();
    wire::SleepCounts* c = st->mutable_sleep();
    c->set_asleep(static_cast<std::int64_t>(z.asleep));
    c->set_particle_steps_slept(static_cast<std::int64_t>(z.particle_steps_slept));
    c->set_sleeps(static_cast<std::int64_t>(z.sleeps));
    c->set_wakes(static_cast<std::int64_t>(z.wakes));
    c->set_steps_all_asleep(static_cast<std::int64_t>(z.steps_all_asleep));
  }
  // With particles asleep, send only those that moved or changed speed (State.partial):
  // nothing when the bed slept throughout, a few rattlers when it almost did.
  const bool same = solver_->revision() == sent_revision_;
  const bool sleeping = solver_->params().sleep.enabled && solver_->sleep_stats().asleep > 0;
  if (may_be_partial && !with_angular_velocity && (same || sleeping) && take_changes(same)) {
    sent_revision_ = solver_->revision();
    st->set_partial(true);
    st->mutable_changed()->Add(changed_.begin(), changed_.end());
    answer.arrays.emplace_back(wire::State::kPositionFieldNumber, changed_position_);
    answer.arrays.emplace_back(wire::State::kVelocityFieldNumber, changed_velocity_);
    fill_bulk(*st);
    return;
  }
  sent_revision_ = solver_->revision();
  position_ = solver_->positions();
  velocity_ = solver_->velocities();
  answer.arrays.emplace_back(wire::State::kPositionFieldNumber, position_);
  answer.arrays.emplace_back(wire::State::kVelocityFieldNumber, velocity_);
  if (with_radii) {
    radius_ = solver_->radii();
    answer.arrays.emplace_back(wire::State::kRadiusFieldNumber, radius_);
  }
  if (with_angular_velocity) {
    angular_velocity_ = solver_->angular_velocities();
    answer.arrays.emplace_back(wire::State::kAngularVelocityFieldNumber, angular_velocity_);
  }
  fill_bulk(*st);
}

bool DemService::take_changes(bool none) {
  changed_.clear();
  changed_position_.clear();
  changed_velocity_.clear();
  if (none) return true;
  const std::vector<Vec3> x = solver_->positions(), v = solver_->velocities();
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!(x[i] == position_[i]) || !(v[i] == velocity_[i])) changed_.push_back(static_cast<std::uint32_t>(i));
  if (changed_.size() > x.size() / 4) return false;  // a full answer is as cheap
  for (std::uint32_t i : changed_) {
    changed_position_.push_back(position_[i] = x[i]);
    changed_velocity_.push_back(velocity_[i] = v[i]);
  }
  return true;
}

void DemService::fill_bulk(wire::State& st) const {
  const dem::Diagnostics diag = solver_->diagnostics(/*with_elastic_energy=*/false);  // not sent
  st.set_kinetic_energy(diag.kinetic_energy);
  st.set_max_overlap_ratio(diag.max_overlap_ratio);
  st.set_mean_contacts(diag.mean_contacts);
  const dem::BedSummary bed = dem::measure_bed(*solver_, diag);
  st.set_bed_height(bed.bed_height);
  st.set_bulk_packing_fraction(bed.bulk_packing);
}

}  // namespace cgc::dem_service
