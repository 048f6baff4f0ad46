#include "orchestrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error.hpp"
#include "core/log.hpp"
#include "plumbing/arrays.hpp"

namespace cgc::coupler {

namespace wire = cgcosim::wire;
using plumbing::Envelope;
using plumbing::Incoming;

namespace {

double seconds_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

Orchestrator::Orchestrator(Scene scene, std::string out_dir, std::string endpoint)
    : scene_(std::move(scene)), out_dir_(std::move(out_dir)), endpoint_(std::move(endpoint)) {
  time_ = time_base(scene_);
  end_tick_ = time_.ticks(scene_.run.duration);
  // Whole coupling steps only: round the end and the frame interval up to a step.
  const Tick n = time_.ticks_per_coupling;
  end_tick_ = ((end_tick_ + n - 1) / n) * n;
  ticks_per_frame_ = std::max<Tick>(n, ((time_.ticks(scene_.output.frame_interval) + n - 1) / n) * n);
  dem_.needed = true;
  fluid_.needed = scene_.needs_fluid();
  drag_ = coupling::drag_laws().make(scene_.coupling.drag_law, "coupling.drag_law");
  gas_ = {scene_.gas.density, scene_.gas.viscosity};
}

Orchestrator::~Orchestrator() = default;

Orchestrator::Peer& Orchestrator::peer(const std::string& name) {
  if (name == "dem") return dem_;
  if (name == "fluid") return fluid_;
  throw ServiceFailure("a process calling itself '" + name + "' connected; only dem and fluid may");
}

std::string Orchestrator::describe(const Peer& p) const {
  std::string s = p.name == "dem" ? "dem_service" : "fluid_service";
  if (p.connected && !p.hello.program().empty())
    s += " (" + p.hello.program() + ", pid " + std::to_string(p.hello.pid()) + " on " + p.hello.host() + ")";
  return s;
}

void Orchestrator::send(Peer& p, Envelope& e, std::span<const plumbing::ArrayField> arrays) {
  if (!socket_->send(p.name, e, arrays)) throw ServiceFailure(describe(p) + " is not connected");
}

Envelope Orchestrator::await(Peer& p, Envelope::BodyCase body, Tick tick) {
  auto check = [&](const Envelope& e) {
    if (e.body_case() != body || e.sim_tick() != tick)
      throw ServiceFailure("unexpected " + plumbing::body_name(e) + " at tick " + std::to_string(e.sim_tick()) +
                           " from " + describe(p) + "; expected " + (body == Envelope::kState ? "State" : "Fields") +
                           " at tick " + std::to_string(tick));
  };
  if (auto& queue = pending_[p.name]; !queue.empty()) {
    Envelope e = std::move(queue.front());
    queue.pop_front();
    check(e);
    return e;
  }
  const auto t0 = Clock::now();
  const auto deadline = plumbing::Millis(static_cast<long>(scene_.run.step_timeout * 1000.0));
  for (;;) {
    Incoming in = socket_->receive(deadline - std::chrono::duration_cast<plumbing::Millis>(Clock::now() - t0));
    switch (in.kind) {
      case Incoming::Kind::kTimeout:
        throw ServiceFailure("no answer from " + describe(p) + " for " +
                             std::to_string(scene_.run.step_timeout) + " s (run.step_timeout) at t = " +
                             std::to_string(time_.seconds(tick)) + " s: it hangs or is far too slow");
      case Incoming::Kind::kPeerLost:
        throw ServiceFailure(describe(peer(in.peer)) + " vanished (" + in.detail + ") at t = " +
                             std::to_string(time_.seconds(tick_)) + " s");
      case Incoming::Kind::kInvalid:
        throw ServiceFailure("invalid message from " + describe(peer(in.peer)) + ": " + in.detail);
      case Incoming::Kind::kMessage:
        break;
    }
    Peer& from = peer(in.peer);
    const Envelope& e = in.envelope;
    if (e.has_error())
      throw ServiceFailure(describe(from) + " failed: " + e.error().message());
    if (&from != &p) {  // the other service answered first: keep it for later
      pending_[from.name].push_back(std::move(in.envelope));
      continue;
    }
    check(e);
    p.wait_seconds += seconds_between(t0, Clock::now());
    return in.envelope;
  }
}

void Orchestrator::handshake() {
  const auto t0 = Clock::now();
  const auto limit = plumbing::Millis(static_cast<long>(scene_.run.connect_timeout * 1000.0));
  auto missing = [&] { return (dem_.needed && !dem_.connected) || (fluid_.needed && !fluid_.connected); };
  while (missing()) {
    const auto left = limit - std::chrono::duration_cast<plumbing::Millis>(Clock::now() - t0);
    Incoming in = socket_->receive(std::max(left, plumbing::Millis(0)));
    if (in.kind == Incoming::Kind::kTimeout) {
      std::string who;
      if (dem_.needed && !dem_.connected) who += "dem_service";
      if (fluid_.needed && !fluid_.connected) who += std::string(who.empty() ? "" : " and ") + "fluid_service";
      throw ServiceFailure(who + " did not connect to " + socket_->endpoint() + " within " +
                           std::to_string(scene_.run.connect_timeout) + " s (run.connect_timeout)");
    }
    if (in.kind == Incoming::Kind::kPeerLost) throw ServiceFailure(in.peer + " disconnected during the handshake");
    auto refuse = [&](const std::string& why) {
      Envelope err;
      err.mutable_error()->set_role(wire::ROLE_COUPLER);
      err.mutable_error()->set_message(why);
      socket_->send(in.peer, err);
      throw ServiceFailure("refused " + in.peer + ": " + why);
    };
    if (in.kind == Incoming::Kind::kInvalid) refuse(in.detail);
    if (!in.envelope.has_hello()) refuse("expected Hello first, got " + plumbing::body_name(in.envelope));
    Peer& p = peer(in.peer);
    const wire::Hello& h = in.envelope.hello();
    const wire::Role want = &p == &dem_ ? wire::ROLE_DEM : wire::ROLE_FLUID;
    if (h.role() != want) refuse("routing id '" + in.peer + "' but role " + wire::Role_Name(h.role()));
    if (!p.needed) refuse("this scene runs no " + describe(p));
    if (p.connected) refuse("a second " + describe(p) + " connected");
    p.connected = true;
    p.hello = h;
    log::info(describe(p), " connected");
  }
  if (fluid_.needed) {
    const auto& caps = fluid_.hello.capabilities();
    const std::string want = "model:" + scene_.fluid.model;
    if (std::find(caps.begin(), caps.end(), want) == caps.end()) {
      std::string offered;
      for (const auto& c : caps)
        if (c.rfind("model:", 0) == 0) offered += (offered.empty() ? "" : ", ") + c.substr(6);
      throw InputError("fluid.model", "'" + scene_.fluid.model + "' is not offered by " + describe(fluid_) +
                                          " (it offers: " + offered + ")");
    }
  }
}

void Orchestrator::send_setup() {
  const std::size_t n = scene_.particles.size();
  // What both services get: the time base, the scene's hash, how long to wait for us.
  auto setup_for = [&](Envelope& e) {
    wire::Setup* s = e.mutable_setup();
    s->set_tick_seconds(time_.dt);
    s->set_ticks_per_step(time_.ticks_per_coupling);
    s->set_scene_hash(scene_.hash);
    s->set_receive_timeout_seconds(scene_.run.step_timeout + 10.0);
    return s;
  };
  Envelope e;
  wire::DemSetup* d = setup_for(e)->mutable_dem();
  plumbing::to_wire(scene_.dem.gravity, d->mutable_gravity());
  d->set_k_n(scene_.dem.k_n);
  d->set_restitution(scene_.dem.restitution);
  d->set_friction(scene_.dem.friction);
  d->set_k_t_ratio(scene_.dem.k_t_ratio);
  plumbing::to_wire(scene_.box_lo, d->mutable_box_lo());
  plumbing::to_wire(scene_.box_hi, d->mutable_box_hi());
  for (bool w : scene_.dem.walls) d->add_walls(w);
  d->set_threads(scene_.dem.threads);
  fine_diameter_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ParticleSpec& p = scene_.particles[i];
    for (int k = 0; k < 3; ++k) d->add_position(p.position[k]);
    for (int k = 0; k < 3; ++k) d->add_velocity(p.velocity[k]);
    for (int k = 0; k < 3; ++k) d->add_angular_velocity(0.0);
    d->add_radius(0.5 * p.diameter);
    d->add_density(p.density);
    fine_diameter_[i] = p.fine_diameter;
  }
  send(dem_, e);

  if (fluid_.needed) {
    Envelope f;
    wire::FluidSetup* fl = setup_for(f)->mutable_fluid();
    fl->set_model(scene_.fluid.model);
    fl->set_nx(scene_.fluid.cells[0]);
    fl->set_ny(scene_.fluid.cells[1]);
    fl->set_nz(scene_.fluid.cells[2]);
    plumbing::to_wire(scene_.box_lo, fl->mutable_box_lo());
    plumbing::to_wire(scene_.box_hi, fl->mutable_box_hi());
    fl->set_gas_density(scene_.gas.density);
    fl->set_gas_viscosity(scene_.gas.viscosity);
    plumbing::to_wire(scene_.gas.velocity, fl->mutable_uniform_velocity());
    if (scene_.gas.inflow_schedule.empty()) {
      fl->add_inflow_time(0.0);
      fl->add_inflow_velocity(scene_.gas.inflow_velocity);
    }
    for (const auto& [t, v] : scene_.gas.inflow_schedule) {
      fl->add_inflow_time(t);
      fl->add_inflow_velocity(v);
    }
    fl->set_pressure_tolerance(scene_.fluid.pressure_tolerance);
    fl->set_max_iterations(scene_.fluid.max_iterations);
    fl->set_threads(scene_.fluid.threads);
    fl->set_convection(scene_.fluid.convection);
    fl->set_explicit_exchange(!scene_.fluid.implicit_exchange);
    fl->set_free_slip_x(scene_.fluid.wall_x == "free_slip");
    fl->set_free_slip_z(scene_.fluid.wall_z == "free_slip");
    fl->set_preconditioner(scene_.fluid.preconditioner);
    send(fluid_, f);
  }

  const Envelope st = await(dem_, Envelope::kState, 0);
  take_state(st.state(), true);
  initial_bed_height_ = st.state().bed_height();
  volume_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    volume_[i] = 4.0 / 3.0 * std::numbers::pi * std::pow(radius_[i], 3);
    total_mass_ += scene_.particles[i].density * volume_[i];
  }
  grid_ = Grid{scene_.fluid.cells[0], scene_.fluid.cells[1], scene_.fluid.cells[2], scene_.box_lo, scene_.box_hi};
  const std::size_t cells = grid_.cells();
  porosity_.assign(cells, 1.0);
  double d_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) d_max = std::max(d_max, 2.0 * radius_[i]);
  if (fluid_.needed) {
    porosity_scheme_ = scene_.coupling.porosity_scheme == "auto" ? coupling::recommended_scheme(grid_, d_max)
                                                                 : scene_.coupling.porosity_scheme;
    mapper_ = std::make_unique<coupling::Mapper>(
        grid_, coupling::MappingParams{porosity_scheme_, scene_.coupling.smoothing_length, scene_.coupling.porosity_floor},
        d_max);
    force_model_ = std::make_unique<coupling::ForceModel>(grid_, drag_, gas_, scene_.dem.gravity);
    log::info("porosity mapping '", porosity_scheme_, "', drag law '", scene_.coupling.drag_law, "'");
  }
  if (fluid_.needed) {
    const Envelope fl = await(fluid_, Envelope::kFields, 0);
    take_fields(fl.fields());
    map_particles();  // the porosity of frame 0
  } else {
    gas_velocity_.assign(cells, Vec3{});
    pressure_.assign(cells, 0.0);
    pressure_gradient_.assign(cells, Vec3{});
  }
}

void Orchestrator::take_state(const wire::State& s, bool with_radii) {
  const std::size_t n = scene_.particles.size();
  if (with_radii) radius_ = plumbing::get_scalars(s.radius(), n, "State.radius from dem_service");
  position_ = plumbing::get_vec3(s.position(), n, "State.position from dem_service");
  velocity_ = plumbing::get_vec3(s.velocity(), n, "State.velocity from dem_service");
  dem_.compute_seconds += s.timing().compute_seconds();
  last_state_.set_kinetic_energy(s.kinetic_energy());
  last_state_.set_max_overlap_ratio(s.max_overlap_ratio());
  last_state_.set_mean_contacts(s.mean_contacts());
  last_state_.set_bed_height(s.bed_height());
  last_state_.set_steps_done(s.steps_done());
  last_state_.set_bulk_packing_fraction(s.bulk_packing_fraction());
}

void Orchestrator::take_fields(const wire::Fields& f) {
  const std::size_t cells = porosity_.size();
  gas_velocity_ = plumbing::get_vec3(f.velocity(), cells, "Fields.velocity from fluid_service");
  pressure_ = plumbing::get_scalars(f.pressure(), cells, "Fields.pressure from fluid_service");
  pressure_gradient_ = plumbing::get_vec3(f.pressure_gradient(), cells, "Fields.pressure_gradient from fluid_service");
  fluid_.compute_seconds += f.timing().compute_seconds();
  fluid_iterations_ = f.iterations();
  iterations_sum_ += f.iterations();
  iterations_max_ = std::max(iterations_max_, f.iterations());
  residual_max_ = std::max(residual_max_, f.residual());
}

coupling::ParticleSet Orchestrator::particle_set() const {
  return {position_, velocity_, radius_, fine_diameter_};
}

// DESIGN.md step 2: porosity and the exchange for the gas, from the particles at tick_ and
// the gas velocity the gas has now (the gas treats it implicitly over the next step).
void Orchestrator::map_particles() {
  const coupling::ParticleSet ps = particle_set();
  const coupling::CellFields& cells = mapper_->map(ps);
  porosity_ = cells.porosity;
  force_model_->exchange(ps, cells, gas_velocity_);
  worst_volume_residual_ = std::max(worst_volume_residual_, cells.volume_residual);
  min_porosity_ = std::min(min_porosity_, cells.min_raw_porosity);
}

double Orchestrator::plane_pressure(double y) const {
  const auto& c = scene_.fluid.cells;
  const double hy = (scene_.box_hi.y - scene_.box_lo.y) / c[1];
  const double f = std::clamp((y - scene_.box_lo.y) / hy - 0.5, 0.0, static_cast<double>(c[1] - 1));
  const int j0 = std::min(static_cast<int>(f), c[1] - 1), j1 = std::min(j0 + 1, c[1] - 1);
  const double w = f - j0;
  double sum = 0.0;
  for (int k = 0; k < c[2]; ++k)
    for (int i = 0; i < c[0]; ++i) {
      const std::size_t a = static_cast<std::size_t>(i) + c[0] * (static_cast<std::size_t>(j0) + c[1] * static_cast<std::size_t>(k));
      const std::size_t b = static_cast<std::size_t>(i) + c[0] * (static_cast<std::size_t>(j1) + c[1] * static_cast<std::size_t>(k));
      sum += (1.0 - w) * pressure_[a] + w * pressure_[b];
    }
  return sum / (static_cast<double>(c[0]) * c[2]);
}

double Orchestrator::slab_porosity() const {
  // Particles by centre: a slab many diameters thick makes the centre rule exact to the
  // few grains that straddle its two faces.
  const double lo = scene_.measure.probe_low, hi = scene_.measure.probe_high;
  double solid = 0.0;
  for (std::size_t i = 0; i < position_.size(); ++i)
    if (position_[i].y >= lo && position_[i].y < hi) solid += volume_[i];
  const double area = (scene_.box_hi.x - scene_.box_lo.x) * (scene_.box_hi.z - scene_.box_lo.z);
  return 1.0 - solid / (area * (hi - lo));
}

double Orchestrator::rms_speed() const {
  return total_mass_ > 0.0 ? std::sqrt(2.0 * last_state_.kinetic_energy() / total_mass_) : 0.0;
}

void Orchestrator::write_bed() const {
  // The particles as they are now, in the layout particles.file reads.
  plumbing::RunFile bed(out_dir_ + "/bed.h5");
  bed.set_attribute("scene", scene_.text);
  bed.set_attribute("time", time_.seconds(tick_));
  const std::uint64_t n = position_.size();
  std::vector<double> d_fine(n), rho(n);
  for (std::size_t i = 0; i < n; ++i) {
    d_fine[i] = fine_diameter_[i];
    rho[i] = scene_.particles[i].density;
  }
  bed.write("/particles/position", &position_.data()->x, {n, 3});
  bed.write("/particles/velocity", &velocity_.data()->x, {n, 3});
  bed.write("/particles/radius", radius_.data(), {n});
  bed.write("/particles/fine_diameter", d_fine.data(), {n});
  bed.write("/particles/density", rho.data(), {n});
}

void Orchestrator::send_exchange_and_advance(Tick next) {
  const auto t0 = Clock::now();
  map_particles();
  Envelope x;
  x.set_sim_tick(tick_);
  x.mutable_exchange();
  const coupling::Exchange& exchange = force_model_->last_exchange();
  const plumbing::ArrayField arrays[] = {
      {wire::Exchange::kPorosityFieldNumber, porosity_},
      {wire::Exchange::kSolidVelocityFieldNumber, exchange.solid_velocity},  // beta-weighted (forces.hpp)
      {wire::Exchange::kBetaFieldNumber, exchange.beta}};
  mapping_seconds_ += seconds_between(t0, Clock::now());
  send(fluid_, x, arrays);
  send_advance(fluid_, next);
}

void Orchestrator::send_advance(Peer& p, Tick next) {
  Envelope a;
  a.set_sim_tick(tick_);
  a.mutable_advance()->set_until_tick(next);
  send(p, a);
}

void Orchestrator::send_forces_and_advance(Tick next) {
  if (fluid_.needed) {  // a DEM-only run has no fluid force to send
    // DESIGN.md step 4: drag with the beta_i of the last exchange and the current gas
    // velocity. In the serial scheme the gas has just advanced with that exchange, so the
    // particles get exactly minus what the gas got (conservation in summary.json).
    const auto t0 = Clock::now();
    const coupling::ParticleForces& pf =
        force_model_->forces(particle_set(), {gas_velocity_, pressure_gradient_}, coupling::DragUpdate::kFrozen);
    force_ = pf.total;
    // Exact only when the DEM holds the drag the gas felt (serial, frozen beta, no
    // re-evaluation during the substeps).
    if (scene_.coupling.scheme == "serial" && !scene_.coupling.linearised_drag)
      worst_momentum_residual_ = std::max(worst_momentum_residual_, force_model_->conservation().momentum_residual);
    Envelope fe;
    fe.set_sim_tick(tick_);
    fe.mutable_forces();
    std::vector<plumbing::ArrayField> arrays;
    if (scene_.coupling.linearised_drag) {
      arrays = {{wire::Forces::kForceFieldNumber, pf.pressure},
                {wire::Forces::kBetaFieldNumber, pf.beta},
                {wire::Forces::kGasVelocityFieldNumber, pf.gas_velocity}};
    } else {
      arrays = {{wire::Forces::kForceFieldNumber, force_}};
    }
    forces_seconds_ += seconds_between(t0, Clock::now());
    send(dem_, fe, arrays);
  }
  send_advance(dem_, next);
}

void Orchestrator::coupling_step() {
  const Tick next = tick_ + time_.ticks_per_coupling;
  if (!fluid_.needed) {
    send_forces_and_advance(next);
  } else if (scene_.coupling.scheme == "serial") {
    // Serial staggered scheme (DESIGN.md): the gas advances first on the solid phase at
    // tick_, then the particles advance under the new gas fields.
    send_exchange_and_advance(next);
    take_fields(await(fluid_, Envelope::kFields, next).fields());
    send_forces_and_advance(next);
  } else {
    // Parallel (Jacobi) scheme: both advance at once from tick_, the particles under the
    // gas fields of tick_ (one coupling interval older than in the serial scheme).
    send_exchange_and_advance(next);
    send_forces_and_advance(next);
    take_fields(await(fluid_, Envelope::kFields, next).fields());
  }
  take_state(await(dem_, Envelope::kState, next).state(), false);
  tick_ = next;
  ++coupling_steps_;
}

void Orchestrator::record_series() {
  const auto t0 = Clock::now();
  out_->append("time", time_.seconds(tick_));
  out_->append("kinetic_energy", last_state_.kinetic_energy());
  out_->append("max_overlap_ratio", last_state_.max_overlap_ratio());
  out_->append("mean_contacts", last_state_.mean_contacts());
  out_->append("bed_height", last_state_.bed_height());
  out_->append("bulk_packing_fraction", last_state_.bulk_packing_fraction());
  if (fluid_.needed) {
    out_->append("pressure_iterations", static_cast<double>(fluid_iterations_));
    // The bed pressure gradient between the two probes, positive when pressure falls
    // upwards (as the Ergun equation gives it).
    const double g = -(plane_pressure(scene_.measure.probe_high) - plane_pressure(scene_.measure.probe_low)) /
                     (scene_.measure.probe_high - scene_.measure.probe_low);
    out_->append("bed_pressure_gradient", g);
    const double eps = slab_porosity();
    out_->append("bed_porosity", eps);
    slab_porosity_.push_back(eps);
    rms_speed_.push_back(rms_speed());
    dpdy_.push_back(g);
    dpdy_time_.push_back(time_.seconds(tick_));
  }
  for (long long id : scene_.output.track) {
    const std::string base = "particle_" + std::to_string(id);
    out_->append(base + "/position", position_[static_cast<std::size_t>(id)]);
    out_->append(base + "/velocity", velocity_[static_cast<std::size_t>(id)]);
    out_->append(base + "/fluid_force", force_.empty() ? Vec3{} : force_[static_cast<std::size_t>(id)]);
  }
  output_seconds_ += seconds_between(t0, Clock::now());
}

void Orchestrator::write_frame() {
  const auto t0 = Clock::now();
  const plumbing::FrameParticles p{position_, velocity_, radius_};
  const plumbing::FrameFields f{scene_.fluid.cells[0], scene_.fluid.cells[1], scene_.fluid.cells[2],
                                porosity_, gas_velocity_, pressure_};
  out_->write_frame(out_->frames_written(), time_.seconds(tick_), p, &f);
  output_seconds_ += seconds_between(t0, Clock::now());
}

void Orchestrator::print_progress(bool final) {
  const auto now = Clock::now();
  if (!final && seconds_between(last_progress_, now) < 2.0) return;
  last_progress_ = now;
  const double wall = seconds_between(start_, now);
  const double t = time_.seconds(tick_), t_end = time_.seconds(end_tick_);
  const double rate = wall > 0 ? static_cast<double>(tick_) / wall : 0.0;
  const double eta = rate > 0 ? static_cast<double>(end_tick_ - tick_) / rate : 0.0;
  char line[200];
  std::snprintf(line, sizeof line, "t = %.4g / %.4g s (%3.0f%%)  %.0f DEM steps/s  wall %.1f s  ETA %.1f s",
                t, t_end, 100.0 * t / t_end, rate, wall, eta);
  log::info(line);
}

void Orchestrator::stop_services(const std::string& reason) {
  for (Peer* p : {&dem_, &fluid_}) {
    if (!p->connected) continue;
    Envelope e;
    e.set_sim_tick(tick_);
    e.mutable_shutdown()->set_reason(reason);
    socket_->send(p->name, e);
  }
}

void Orchestrator::write_summary(const std::string& status, const std::string& error) {
  const double wall = seconds_between(start_, Clock::now());
  const auto& traffic = socket_->stats();
  double waiting = dem_.wait_seconds + fluid_.wait_seconds;
  double service_compute = dem_.compute_seconds + fluid_.compute_seconds;
  // Decoding happens inside the waits; encoding and sending outside them.
  const double messaging = std::max(0.0, waiting - service_compute) + traffic.encode_seconds;
  plumbing::Json j;
  j.set("status", status);
  if (!error.empty()) j.set("error", error);
  j.set("scene", scene_.name);
  j.set("scene_hash", scene_.hash);
  j.set("wall_seconds", wall);
  j.set("sim_seconds", time_.seconds(tick_));
  j.set("particles", position_.size());
  j.set("dem_steps", static_cast<long long>(tick_));
  j.set("dem_time_step", time_.dt);
  j.set("coupling_interval", time_.coupling_interval());
  j.set("coupling_steps", coupling_steps_);
  j.set("drag_law", scene_.coupling.drag_law);
  j.object("gas").set("density", gas_.density).set("viscosity", gas_.viscosity);
  j.set("gravity", std::vector<double>{scene_.dem.gravity.x, scene_.dem.gravity.y, scene_.dem.gravity.z});
  j.set("particle_steps_per_second", wall > 0 ? static_cast<double>(tick_) * static_cast<double>(position_.size()) / wall : 0.0);
  j.set("bed_height", last_state_.bed_height());
  j.set("bulk_packing_fraction", last_state_.bulk_packing_fraction());
  j.set("mean_contacts", last_state_.mean_contacts());
  j.set("max_overlap_ratio", last_state_.max_overlap_ratio());
  j.set("rms_speed", rms_speed());
  if (scene_.run.settle_speed > 0.0) j.set("settled", settled_);
  if (fluid_.needed) {
    plumbing::Json& c = j.object("coupling");
    c.set("porosity_scheme", porosity_scheme_);
    c.set("porosity_floor_hits", mapper_ ? mapper_->floor_hits_total() : std::size_t{0});
    c.set("min_porosity_before_floor", min_porosity_);
    c.set("worst_momentum_residual", worst_momentum_residual_);
    c.set("worst_solid_volume_residual", worst_volume_residual_);
    plumbing::Json& ps = j.object("pressure_solve");
    ps.set("mean_iterations", coupling_steps_ ? static_cast<double>(iterations_sum_) / static_cast<double>(coupling_steps_) : 0.0);
    ps.set("max_iterations", iterations_max_);
    ps.set("max_final_residual", residual_max_);
  }
  if (!dpdy_.empty()) {
    // Means (and the gradient's standard deviation) over the second half of the run
    // (PAPER.md: time mean with one standard deviation).
    const double half = 0.5 * time_.seconds(tick_);
    auto second_half = [&](const std::vector<double>& series) {
      std::vector<double> kept;
      for (std::size_t k = 0; k < series.size(); ++k)
        if (dpdy_time_[k] >= half) kept.push_back(series[k]);
      return kept;
    };
    auto mean_of = [](const std::vector<double>& x) {
      double sum = 0.0;
      for (double v : x) sum += v;
      return x.empty() ? 0.0 : sum / static_cast<double>(x.size());
    };
    const std::vector<double> g = second_half(dpdy_);
    const double mean = mean_of(g);
    double sum2 = 0.0;
    for (double v : g) sum2 += (v - mean) * (v - mean);
    j.set("dpdy_mean", mean);
    j.set("dpdy_std", g.size() > 1 ? std::sqrt(sum2 / static_cast<double>(g.size() - 1)) : 0.0);
    j.set("bed_porosity", mean_of(second_half(slab_porosity_)));
    // A lift-off indicator: a fixed bed is still, a fluidised one stirs.
    j.set("rms_speed_mean", mean_of(second_half(rms_speed_)));
    j.set("initial_bed_porosity", slab_porosity_.front());
    j.set("inflow_velocity", scene_.gas.inflow_schedule.empty() ? scene_.gas.inflow_velocity
                                                                : scene_.gas.inflow_schedule.back().second);
    double d_fine = 0.0, rho = 0.0;  // the bed's represented diameter and density (means)
    for (std::size_t i = 0; i < fine_diameter_.size(); ++i) {
      d_fine += fine_diameter_[i];
      rho += scene_.particles[i].density;
    }
    j.set("fine_diameter", d_fine / static_cast<double>(fine_diameter_.size()));
    j.set("particle_density", rho / static_cast<double>(fine_diameter_.size()));
    j.set("bed_height_growth", last_state_.bed_height() - initial_bed_height_);
    j.set("probes", std::vector<double>{scene_.measure.probe_low, scene_.measure.probe_high});
  }
  if (fluid_.needed) {  // where the cells of run.h5's fields lie
    plumbing::Json& g = j.object("grid");
    g.set("cells", std::vector<double>(scene_.fluid.cells.begin(), scene_.fluid.cells.end()));
    g.set("lo", std::vector<double>{scene_.box_lo.x, scene_.box_lo.y, scene_.box_lo.z});
    g.set("hi", std::vector<double>{scene_.box_hi.x, scene_.box_hi.y, scene_.box_hi.z});
  }
  plumbing::Json& share = j.object("wall_share");
  if (wall > 0) {
    share.set("dem", dem_.compute_seconds / wall);
    share.set("fluid", fluid_.compute_seconds / wall);
    share.set("mapping", mapping_seconds_ / wall);
    share.set("forces", forces_seconds_ / wall);
    share.set("output", output_seconds_ / wall);
    share.set("messaging", messaging / wall);
  }
  if (coupling_steps_ > 0) {  // the cost of one coupling step, by part
    const double per = 1e3 / static_cast<double>(coupling_steps_);
    plumbing::Json& step = j.object("per_step_ms");
    step.set("dem", dem_.compute_seconds * per);
    step.set("fluid", fluid_.compute_seconds * per);
    step.set("mapping", mapping_seconds_ * per);
    step.set("forces", forces_seconds_ * per);
    step.set("messaging", messaging * per);
    step.set("waiting_for_dem", dem_.wait_seconds * per);
    step.set("waiting_for_fluid", fluid_.wait_seconds * per);
  }
  plumbing::Json& msg = j.object("messaging");
  msg.set("messages_sent", static_cast<long long>(traffic.messages_sent));
  msg.set("messages_received", static_cast<long long>(traffic.messages_received));
  msg.set("bytes_sent", static_cast<long long>(traffic.bytes_sent));
  msg.set("bytes_received", static_cast<long long>(traffic.bytes_received));
  msg.set("seconds", messaging);
  if (!scene_.output.track.empty() && !velocity_.empty()) {
    plumbing::Json& tr = j.object("tracked");
    for (long long id : scene_.output.track) {
      const auto i = static_cast<std::size_t>(id);
      plumbing::Json& t = tr.object(std::to_string(id));
      t.set("diameter", 2.0 * radius_[i]);
      t.set("fine_diameter", fine_diameter_[i]);
      t.set("density", scene_.particles[i].density);
      t.set("final_position", std::vector<double>{position_[i].x, position_[i].y, position_[i].z});
      t.set("final_velocity", std::vector<double>{velocity_[i].x, velocity_[i].y, velocity_[i].z});
    }
  }
  j.write(out_dir_ + "/summary.json");
}

int Orchestrator::run() {
  start_ = last_progress_ = Clock::now();
  int code = kExitOk;
  std::string status = "ok", error;
  try {
    out_ = std::make_unique<plumbing::RunFile>(out_dir_ + "/run.h5");
    out_->set_attribute("scene", scene_.text);
    out_->set_attribute("scene_hash", scene_.hash);
    out_->set_attribute("dem_time_step", time_.dt);
    out_->set_attribute("coupling_interval", time_.coupling_interval());
    socket_ = std::make_unique<plumbing::CouplerSocket>(endpoint_);
    log::info("scene '", scene_.name, "': ", scene_.particles.size(), " particles, DEM step ", time_.dt,
              " s, ", time_.ticks_per_coupling, " DEM steps per coupling interval of ",
              time_.coupling_interval(), " s, ", end_tick_ / time_.ticks_per_coupling, " coupling steps");
    log::info("listening on ", socket_->endpoint());
    handshake();
    send_setup();
    record_series();
    write_frame();
    while (tick_ < end_tick_) {
      coupling_step();
      record_series();
      settled_ = scene_.run.settle_speed > 0.0 && time_.seconds(tick_) >= scene_.run.settle_min_time &&
                 rms_speed() < scene_.run.settle_speed;
      if (tick_ % ticks_per_frame_ == 0 || tick_ == end_tick_ || settled_) write_frame();
      print_progress(false);
      if (settled_) {
        log::info("settled at t = ", time_.seconds(tick_), " s: rms speed ", rms_speed(), " m/s < ",
                  scene_.run.settle_speed, " m/s (run.settle_speed)");
        break;
      }
    }
    write_bed();
    print_progress(true);
    stop_services("run complete");
  } catch (const InputError& e) {
    code = kExitBadInput;
    status = "bad_input";
    error = e.what();
  } catch (const std::exception& e) {
    code = kExitRunFailed;
    status = "failed";
    error = e.what();
  }
  if (code != kExitOk) {
    log::error(error);
    if (socket_) stop_services("run stopped: " + error);
  }
  try {
    if (out_) out_->flush();
    if (socket_) write_summary(status, error);
  } catch (const std::exception& e) {
    log::error("while saving the output: ", e.what());
    if (code == kExitOk) code = kExitRunFailed;
  }
  out_.reset();
  if (code == kExitOk) log::info("results in ", out_dir_, "/run.h5 and ", out_dir_, "/summary.json");
  return code;
}

}  // namespace cgc::coupler
