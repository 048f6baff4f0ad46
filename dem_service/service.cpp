#include "service.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/bytes.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "dem/bed.hpp"
#include "dem/contact.hpp"
#include "plumbing/arrays.hpp"
#include "wire_setup.hpp"

namespace cgc::dem_service {

namespace wire = cgcosim::wire;
using plumbing::Envelope;

std::string DemService::program() const { return "dem_service 0.1.0"; }

std::vector<std::string> DemService::capabilities() const {
  std::vector<std::string> out;
  for (const std::string& name : dem::contact_laws().names()) out.push_back("contact:" + name);
  // What a scene may ask of this engine beyond its laws (docs/PROTOCOL.md, Hello).
  for (const char* c : {"engine:native", "sleep", "linearised_drag", "open_faces"}) out.push_back(c);
  return out;
}

void DemService::setup(const wire::Setup& s, plumbing::Reply& answer) {
  if (!s.has_dem()) throw RunError("Setup for dem_service carries no DemSetup");
  SetupRequest request = read_setup(s.dem());
  dem::Params& p = request.params;
  std::vector<dem::Particle>& particles = request.particles;
  const std::size_t n = particles.size();
  if (p.threads > 0) omp_set_num_threads(p.threads);

  // This DEM's own step for its law and these particles, fitted to the coupling interval.
  const dem::StepChoice step =
      dem::choose_time_step(p, particles, request.coupling_interval, request.time_step, request.time_step_fraction,
                            request.steps_multiple);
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
  held_.take(data.forces(), solver_->size());
  solver_->set_external_forces(held_.force);
  solver_->set_linearised_drag(held_.beta, held_.gas_velocity);
}

void DemService::advance(Tick from, const wire::Advance& request, plumbing::Reply& answer) {
  solver_->advance(request.until_tick() - from);
  fill_state(answer, false, request.with_angular_velocity(), true);
}

std::string DemService::checkpoint() const {
  ByteWriter o;
  o.put(solver_->save());
  o.put(sent_revision_);
  o.put(sent_removed_);
  for (const auto* a : {&position_, &velocity_, &held_.force, &held_.gas_velocity}) o.put(*a);
  o.put(radius_);
  o.put(held_.beta);
  return o.take();
}

void DemService::restore(std::string_view image, plumbing::Reply& answer) {
  ByteReader in(image, "the dem_service checkpoint");
  std::string solver;
  in.get(solver);
  solver_->restore(solver);
  in.get(sent_revision_);
  in.get(sent_removed_);
  if (sent_removed_ > solver_->removed().size()) throw RunError("the dem_service checkpoint reports removals the solver has not made");
  const std::size_t n = solver_->size();
  for (auto* a : {&position_, &velocity_}) in.get(*a, keeps_particles() ? n : 0, "particles");
  in.get(held_.force);
  in.get(held_.gas_velocity);
  in.get(radius_, n, "radii");
  in.get(held_.beta);
  in.finish();
  if (!(held_.force.empty() || held_.force.size() == n) || !(held_.beta.empty() || held_.beta.size() == n) ||
      held_.gas_velocity.size() != held_.beta.size())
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
  const bool partial = may_be_partial && (same || sleeping) && take_changes(same);
  sent_revision_ = solver_->revision();
  if (partial) {
    st->set_partial(true);
    st->mutable_changed()->Add(changed_.begin(), changed_.end());
    answer.arrays.emplace_back(wire::State::kPositionFieldNumber, changed_position_);
    answer.arrays.emplace_back(wire::State::kVelocityFieldNumber, changed_velocity_);
  } else if (keeps_particles()) {  // the next partial answer is told against these
    position_ = solver_->positions();
    velocity_ = solver_->velocities();
    answer.arrays.emplace_back(wire::State::kPositionFieldNumber, position_);
    answer.arrays.emplace_back(wire::State::kVelocityFieldNumber, velocity_);
  } else {
    add_streamed(answer, wire::State::kPositionFieldNumber, dem::Solver::ById::kPosition);
    add_streamed(answer, wire::State::kVelocityFieldNumber, dem::Solver::ById::kVelocity);
  }
  if (with_radii && !partial) {
    radius_ = solver_->radii();
    answer.arrays.emplace_back(wire::State::kRadiusFieldNumber, radius_);
  }
  // The spins, when asked for, go whole, beside the changed particles of a partial answer
  // too (they are not kept to tell changes against): a run that may stop at any step
  // (run.stop_when) asks every step.
  if (with_angular_velocity)
    add_streamed(answer, wire::State::kAngularVelocityFieldNumber, dem::Solver::ById::kAngularVelocity);
  fill_bulk(*st);
}

bool DemService::keeps_particles() const { return solver_->params().sleep.enabled; }

void DemService::add_streamed(plumbing::Reply& answer, int field, dem::Solver::ById what) const {
  const dem::Solver* solver = solver_.get();
  answer.arrays.emplace_back(field, 3 * solver->size(), [solver, what](const plumbing::ArrayField::Sink& sink) {
    solver->stream(what, [&](std::span<const Vec3> block) {
      sink(std::span<const double>(&block.data()->x, 3 * block.size()));
    });
  });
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

void DemService::fill_bulk(wire::State& st) {
  const std::vector<dem::Removal>& gone = solver_->removed();
  if (sent_removed_ < gone.size()) {
    std::vector<std::uint32_t> ids;
    for (std::size_t k = sent_removed_; k < gone.size(); ++k) ids.push_back(gone[k].id);
    std::sort(ids.begin(), ids.end());
    st.mutable_removed()->Add(ids.begin(), ids.end());
    sent_removed_ = gone.size();
  }
  double mass = 0.0;
  for (const dem::Removal& g : gone) mass += g.mass;
  st.set_removed_total(static_cast<std::int64_t>(gone.size()));
  st.set_removed_mass(mass);
  const dem::Diagnostics diag = solver_->diagnostics(/*with_elastic_energy=*/false);  // not sent
  st.set_kinetic_energy(diag.kinetic_energy);
  st.set_max_overlap_ratio(diag.max_overlap_ratio);
  st.set_max_overlap_particle(static_cast<std::uint32_t>(diag.max_overlap_particle));
  st.set_mean_contacts(diag.mean_contacts);
  const dem::BedSummary bed = dem::measure_bed(*solver_, diag);
  st.set_bed_height(bed.bed_height);
  st.set_bulk_packing_fraction(bed.bulk_packing);
}

}  // namespace cgc::dem_service
