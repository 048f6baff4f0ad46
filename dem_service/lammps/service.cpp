#include "service.hpp"

#include "core/error.hpp"
#include "core/log.hpp"
#include "dem/bed.hpp"
#include "plumbing/arrays.hpp"

namespace cgc::dem_lammps {

namespace wire = cgcosim::wire;

std::string LammpsService::program() const {
  return "dem_lammps 0.1.0 (LAMMPS " + std::to_string(engine_.lammps_version()) + ", " +
         std::to_string(engine_.ranks()) + " MPI rank" + (engine_.ranks() > 1 ? "s)" : ")");
}

std::vector<std::string> LammpsService::capabilities() const {
  return {"contact:linear_spring_dashpot", "engine:lammps"};
}

void LammpsService::setup(const wire::Setup& s, plumbing::Reply& answer) {
  if (!s.has_dem()) throw RunError("Setup for dem_lammps carries no DemSetup");
  dem_service::SetupRequest request = dem_service::read_setup(s.dem());
  dem::Params& p = request.params;
  if (p.threads > 0) log::info("dem.threads = ", p.threads, " is not used: the lammps engine runs MPI ranks of one thread");
  // The step as dem_service chooses it: the law's contact time and stable bound, in one place.
  const dem::StepChoice step = dem::choose_time_step(p, request.particles, request.coupling_interval,
                                                     request.time_step, request.time_step_fraction,
                                                     request.steps_multiple);
  p.dt = step.dt;
  Engine::check(p, request.particles);
  engine_.setup(p, request.particles);
  engine_.gather();
  log::info(engine_.size(), " particles, law ", p.contact_law, ", dt = ", p.dt, " s (", step.steps_per_interval,
            " per coupling interval; t_c = ", step.contact_time, " s, stable up to ", step.stable_step, " s)");
  fill_state(answer, true, false);
  wire::DemStep* out = answer.envelope.mutable_state()->mutable_step();
  out->set_time_step(step.dt);
  out->set_ticks_per_step(step.steps_per_interval);
  out->set_contact_time(step.contact_time);
  out->set_stable_time_step(step.stable_step);
}

void LammpsService::accept(const plumbing::Envelope& data) {
  if (!data.has_forces()) throw RunError("dem_lammps takes Forces, got " + plumbing::body_name(data));
  held_.take(data.forces(), engine_.size());
  if (!held_.beta.empty())
    throw InputError("coupling.linearised_drag",
                     "the lammps engine does not re-evaluate a linearised drag (use dem.engine: native)");
  engine_.set_external_forces(held_.force);
}

void LammpsService::advance(Tick from, const wire::Advance& request, plumbing::Reply& answer) {
  engine_.advance(request.until_tick() - from);
  engine_.gather();
  fill_state(answer, false, request.with_angular_velocity());
}

void LammpsService::fill_state(plumbing::Reply& answer, bool with_radii, bool with_angular_velocity) const {
  wire::State* st = answer.envelope.mutable_state();
  st->set_steps_done(engine_.steps_done());
  answer.arrays.emplace_back(wire::State::kPositionFieldNumber, engine_.positions());
  answer.arrays.emplace_back(wire::State::kVelocityFieldNumber, engine_.velocities());
  if (with_radii) answer.arrays.emplace_back(wire::State::kRadiusFieldNumber, engine_.radii());
  if (with_angular_velocity)
    answer.arrays.emplace_back(wire::State::kAngularVelocityFieldNumber, engine_.angular_velocities());
  const dem::Diagnostics diag = engine_.diagnostics();
  st->set_kinetic_energy(diag.kinetic_energy);
  st->set_max_overlap_ratio(diag.max_overlap_ratio);
  st->set_max_overlap_particle(static_cast<std::uint32_t>(diag.max_overlap_particle));
  st->set_mean_contacts(diag.mean_contacts);
  const dem::BedSummary bed = dem::measure_bed(engine_.radii(), engine_.params().walls, diag);
  st->set_bed_height(bed.bed_height);
  st->set_bulk_packing_fraction(bed.bulk_packing);
}

}  // namespace cgc::dem_lammps
