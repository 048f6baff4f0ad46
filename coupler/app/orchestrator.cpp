#include "app/orchestrator.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>

#include "app/guards.hpp"
#include "app/interphase.hpp"
#include "app/links.hpp"
#include "app/scheme.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/sphere.hpp"
#include "coupling/statistics.hpp"

namespace cgc::coupler {
namespace {

std::atomic<int> stop_signal{0};

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

void request_stop(int signal) { stop_signal = signal; }

Orchestrator::Orchestrator(Scene scene, std::string out_dir, std::string endpoint, std::string keys_dir,
                           std::optional<Checkpoint> resume)
    : scene_(std::move(scene)),
      endpoint_(std::move(endpoint)),
      keys_dir_(std::move(keys_dir)),
      recorder_(scene_, std::move(out_dir)),
      resume_(std::move(resume)) {}

Orchestrator::~Orchestrator() = default;

double Orchestrator::interval() const { return time_.seconds(state_.interval.ticks(time_.ticks_per_coupling)); }

void Orchestrator::set_up() {
  // The DEM first: it chooses the step, which is the fluid's unit of time.
  links_->dem().send_setup(scene_);
  const DemStep step = links_->dem().await_setup(scene_, state_.particles);
  time_ = {step.time_step, step.ticks_per_step};
  // Whole coupling steps only: round the end and the frame interval up to a step.
  const Tick n = time_.ticks_per_coupling;
  end_tick_ = (time_.ticks(scene_.run.duration) + n - 1) / n * n;
  ticks_per_frame_ = std::max<Tick>(n, (time_.ticks(scene_.output.frame_interval) + n - 1) / n * n);
  recorder_.set_time(time_, end_tick_);
  log::info("scene '", scene_.name, "': ", scene_.particles.size(), " particles, DEM step ",
            time_.dt, " s (", time_.dt / step.contact_time,
            " of the contact time, the DEM's bound is ", step.stable_time_step, " s), ", n,
            " DEM steps per coupling interval of ", time_.coupling_interval(), " s, ",
            end_tick_ / n, " coupling steps");
  if (scene_.needs_fluid()) links_->fluid().send_setup(scene_, time_);

  const std::size_t count = scene_.particles.size();
  state_.initial_bed_height = state_.particles.bed_height;
  state_.fine_diameter.resize(count);
  state_.density.resize(count);
  state_.volume.resize(count);
  double d_max = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const double r = state_.particles.radius[i];
    state_.fine_diameter[i] = scene_.particles[i].fine_diameter;
    state_.density[i] = scene_.particles[i].density;
    state_.volume[i] = sphere_volume(r);
    state_.total_mass += state_.density[i] * state_.volume[i];
    d_max = std::max(d_max, 2.0 * r);
  }
  state_.take_removals();  // particles set up outside an open face
  if (scene_.dem.kappa_scaled_contacts)
    log::info("coarse-grain contacts scaled by kappa = ", scene_.dem.kappa, ": k_n = ", scene_.dem.contact_k_n(),
              " N/m");
  const Grid grid = scene_.grid();
  state_.porosity.assign(grid.cells(), 1.0);
  if (scene_.needs_fluid()) {
    interphase_ = std::make_unique<Interphase>(scene_, grid, d_max);
    log::info("porosity mapping '", interphase_->porosity_scheme(), "', drag law '",
              scene_.coupling.drag_law, "'");
    links_->fluid().await_fields(0, state_.gas);
    account_gas();
    interphase_->map(state_);  // the porosity of frame 0
  } else {                     // no gas: still air in the frames
    state_.gas.velocity.assign(grid.cells(), Vec3{});
    state_.gas.pressure.assign(grid.cells(), 0.0);
    state_.gas.pressure_gradient.assign(grid.cells(), Vec3{});
  }
  // The guards with numbers (guards.hpp): from the DEM's own step and the bed it reported.
  if (scene_.coupling.adaptive) {
    state_.interval.start_level = start_level(scene_, run_inputs(scene_, step, state_.particles, time_.coupling_interval()));
    state_.interval.level = state_.interval.start_level;
    log::info("coupling.interval auto: starting at ", interval(), " s (max ", time_.coupling_interval(),
              " s, min ", time_.seconds(IntervalState::ticks(n, kIntervalLevels)), " s)");
  }
  GuardInputs guard_in = run_inputs(scene_, step, state_.particles, interval());
  if (interphase_) {  // the floor in the first mapping
    guard_in.floor_hits = static_cast<double>(state_.floor.hits);
    guard_in.floor_lowest = state_.floor.lowest;
    guard_in.floor_passing = interphase_->floor_passing(kFloorShareLimit);
  }
  enforce(assess(scene_, guard_in));
  watch_ = std::make_unique<RunWatch>(scene_);
  SchemeParts parts{links_->dem(), interphase_ ? &links_->fluid() : nullptr, interphase_.get(), {}};
  const Scene::Run::Skip& skip = scene_.run.skip;
  parts.hold = {skip.steady_gas,      skip.gas_tolerance,       time_.ticks(skip.gas_max_hold),
                time_.dt,             scene_.grid(),            scene_.gas.inflow_schedule,
                skip.quiet_steps};
  scheme_ = make_scheme(interphase_ ? scene_.coupling.scheme : "dem_only", parts);
}

bool Orchestrator::answer_known() {
  const double t = time_.seconds(state_.tick);
  if (scene_.run.settle_speed > 0.0 && t >= scene_.run.settle_min_time) {
    if (const double speed = Recorder::rms_speed(state_); speed < scene_.run.settle_speed) {
      state_.stop.reason = "settled";
      log::info("settled at t = ", t, " s: rms speed ", speed, " m/s < ", scene_.run.settle_speed,
                " m/s (run.settle_speed)");
      return true;
    }
  }
  const auto& rule = scene_.run.stop_when;
  if (!rule.enabled) return false;
  std::string why;
  for (const std::string& name : rule.series) {
    const coupling::StopCheck c = coupling::check_known(state_.series.named(name), sample_spacing(state_, time_, scene_.coupling.adaptive),
                                                        stop_rule(scene_));
    if (!c.known) return false;
    why = why.empty() || why == c.why ? c.why : "precision";  // steady only when every series is
  }
  state_.stop = {why, true};
  log::info("run.stop_when: ", why == "steady" ? "steady" : "known", " to ", rule.tolerance, " at t = ", t,
            " s; stopping");
  return true;
}

void Orchestrator::restore() {
  const auto t0 = std::chrono::steady_clock::now();
  const Checkpoint& c = *resume_;
  const Tick n = time_.ticks_per_coupling;
  if (time_.dt != c.time_step || n != c.ticks_per_coupling)
    throw InputError("--resume", "the DEM chose a step of " + std::to_string(time_.dt) + " s (" + std::to_string(n) +
                                     " per coupling interval), the checkpoint's run " + std::to_string(c.time_step) +
                                     " s (" + std::to_string(c.ticks_per_coupling) + ")");
  if (c.tick >= end_tick_)
    throw InputError("run.duration", "the checkpoint is at t = " + std::to_string(time_.seconds(c.tick)) +
                                         " s, at or past the end of this run: give a longer run.duration to go on");
  load_state(c.state, state_);
  state_.quiet_steps = c.quiet_steps;
  recorder_.restored(state_);
  if (state_.interval.level < 0 || state_.interval.level > kIntervalLevels ||
      c.tick % state_.interval.ticks(n) != 0)
    throw InputError("--resume", "the checkpoint is not at a coupling step (damaged)");
  if (state_.tick != c.tick || state_.particles.position.size() != scene_.particles.size())
    throw InputError("--resume", "the coupler's image does not fit the checkpoint (damaged)");
  if (interphase_) interphase_->restore(c.interphase);
  // Each service continues from its image; its answer must be the state the coupler holds.
  DemState dem;
  // Those it removed before: its answer reports only new ones.
  dem.removed = state_.particles.removed;
  dem.removed_total = state_.particles.removed_total;
  links_->dem().restore(c.tick, c.dem, dem);
  if (!same_bits(dem.position, state_.particles.position) || !same_bits(dem.velocity, state_.particles.velocity) ||
      dem.removed_total != state_.particles.removed_total || !dem.newly_removed.empty())
    throw ServiceFailure("dem_service restored particles other than those of the checkpoint");
  if (interphase_) {
    GasState gas;
    links_->fluid().restore(c.tick, c.fluid, gas);
    if (!same_bits(gas.velocity, state_.gas.velocity) || !same_bits(gas.pressure, state_.gas.pressure))
      throw ServiceFailure("fluid_service restored gas fields other than those of the checkpoint");
  }
  log::info("resumed from the checkpoint at t = ", time_.seconds(c.tick), " s (coupling step ",
            state_.coupling_steps, "; the services restored in ",
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), " s)");
}

void Orchestrator::write_checkpoint(RunReport& report) {
  const auto t0 = std::chrono::steady_clock::now();
  scheme_->catch_up(false, state_);  // the services' images are of state_.tick
  links_->dem().request_checkpoint(state_.tick);
  if (interphase_) links_->fluid().request_checkpoint(state_.tick);
  Checkpoint c;
  c.tick = state_.tick;
  c.time_step = time_.dt;
  c.ticks_per_coupling = time_.ticks_per_coupling;
  c.scene_text = scene_.text;
  c.scene_hash = scene_.hash;
  c.resume_hash = scene_.resume_hash;
  c.dem = links_->dem().await_checkpoint(state_.tick);
  if (interphase_) c.fluid = links_->fluid().await_checkpoint(state_.tick);
  c.state = save_state(state_);
  if (interphase_) c.interphase = interphase_->save();
  c.output = recorder_.flush_for_checkpoint();
  c.wall_seconds = recorder_.run_wall();
  c.quiet_steps = state_.quiet_steps;
  c.frames = recorder_.frames();
  // The end frame of a run that stops off the frame grid (run.duration, a stop rule) is not
  // one of a run that goes on: left out here, a resume cuts it like anything written later.
  if (state_.tick % ticks_per_frame_ != 0 && !c.frames.empty() && c.frames.back().time == time_.seconds(state_.tick)) {
    c.frames.pop_back();
    --c.output.frames;
  }
  const double bytes = static_cast<double>(c.state.size() + c.interphase.size() + c.dem.state.size() + c.fluid.state.size());
  recorder_.check_room_for_checkpoint(bytes);  // the last checkpoint stays whole either way
  coupler::write_checkpoint(recorder_.out_dir(), c, state_);
  report.checkpoint_time = time_.seconds(state_.tick);
  ++report.checkpoints;
  log::info("checkpoint at t = ", report.checkpoint_time, " s: ", checkpoint_path(recorder_.out_dir()), " (",
            bytes / 1e6, " MB, ", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), " s)");
}

void Orchestrator::account_gas() {
  CouplingStats& s = state_.stats;
  s.iterations_sum += state_.gas.iterations;
  s.iterations_max = std::max(s.iterations_max, state_.gas.iterations);
  s.residual_max = std::max(s.residual_max, state_.gas.residual);
}

int Orchestrator::run() {
  int code = kExitOk;
  RunReport report;
  try {
    if (resume_) {
      recorder_.resume(resume_->output, resume_->frames, resume_->tick, resume_->wall_seconds);
      report.resumed_from = static_cast<double>(resume_->tick) * resume_->time_step;
    } else {
      recorder_.start();
    }
    links_ = std::make_unique<Links>(endpoint_, scene_.run.step_timeout,
                                     static_cast<std::int64_t>(largest_message(scene_)), keys_dir_);
    log::info("listening on ", links_->endpoint());
    links_->handshake(scene_, scene_.run.connect_timeout);
    const bool checkpoints = links_->checkpoints();
    if (!checkpoints && (scene_.run.checkpoint_interval > 0.0 || resume_))
      throw InputError(resume_ ? "--resume" : "run.checkpoint_interval",
                       "a service of this run does not offer checkpoints (its Hello lacks \"checkpoint\")");
    set_up();
    if (resume_) {
      restore();
    } else {
      recorder_.record(state_, {});
      recorder_.write_frame(state_);
    }
    const bool may_stop = scene_.run.settle_speed > 0.0 || scene_.run.stop_when.enabled;
    const Tick n = time_.ticks_per_coupling;
    const Tick ticks_per_checkpoint =
        scene_.run.checkpoint_interval > 0.0 ? std::max<Tick>(n, (time_.ticks(scene_.run.checkpoint_interval) + n - 1) / n * n) : 0;
    Tick checkpointed = resume_ ? state_.tick : -1;
    while (state_.tick < end_tick_) {
      const Tick next = state_.tick + state_.interval.ticks(time_.ticks_per_coupling);
      // The spins go to bed.h5: ask for them when this step may be the last.
      scheme_->step(next, next == end_tick_ || may_stop, state_);
      if (const DemState& p = state_.particles; !p.newly_removed.empty()) {
        if (p.removed_total == static_cast<long long>(p.newly_removed.size()))
          log::info("particles leave the domain through an open face: the first ", p.newly_removed.size(), " by t = ",
                    time_.seconds(next), " s (removed and counted: particles_removed, mass_removed in run.h5)");
        state_.take_removals();
      }
      if (const DemState& p = state_.particles; p.partial) {
        ++state_.skipped.partial_states;
        state_.skipped.particles_not_sent += p.position.size() - p.changed.size();
        if (p.changed.empty()) ++state_.skipped.unchanged_states;
      }
      if (interphase_) account_gas();
      const double step_interval = time_.seconds(next - state_.tick);
      state_.tick = next;
      ++state_.coupling_steps;
      const Watched watched = watch_->check(state_, state_.coupling_steps, time_.seconds(state_.tick), step_interval);
      if (scene_.coupling.adaptive)
        IntervalControl::update(state_.interval, watched, state_.tick, time_.ticks_per_coupling, time_.dt);
      recorder_.record(state_, interphase_ ? interphase_->last_force() : std::span<const Vec3>{});
      const bool done = answer_known();
      if (state_.tick % ticks_per_frame_ == 0 || state_.tick == end_tick_ || done) recorder_.write_frame(state_);
      recorder_.progress(state_, false);
      if (done) break;
      if (const int sig = stop_signal.load(); sig != 0) {
        log::warn(strsignal(sig), ": stopping at t = ", time_.seconds(state_.tick), " s",
                  checkpoints ? ", with a checkpoint" : " (no checkpoint: a service does not offer them)");
        report.status = "interrupted";
        break;
      }
      if (ticks_per_checkpoint > 0 && state_.tick % ticks_per_checkpoint == 0 && state_.tick < end_tick_) {
        write_checkpoint(report);
        checkpointed = state_.tick;
      }
    }
    scheme_->catch_up(true, state_);  // the spins, for bed.h5
    // The last state is kept too: when the run was interrupted (to go on later), and at the
    // end of a run that writes checkpoints (to go on with a longer run.duration).
    if (checkpoints && checkpointed != state_.tick && (report.status == "interrupted" || ticks_per_checkpoint > 0))
      write_checkpoint(report);
    if (report.status == "interrupted") {
      recorder_.progress(state_, true);
      links_->stop(state_.tick, "run interrupted");
      code = kExitInterrupted;
    } else {
    if (scene_.run.stop_when.enabled && !state_.stop.precision_reached)
      log::warn("run.stop_when: the tolerance ", scene_.run.stop_when.tolerance, " was not reached in ",
                time_.seconds(state_.tick), " s (run.duration); summary.json gives the precision reached");
    recorder_.write_bed(state_);
    recorder_.progress(state_, true);
    links_->stop(state_.tick, "run complete");
    }
  } catch (const InputError& e) {
    code = kExitBadInput;
    report.status = "bad_input";
    report.error = e.what();
  } catch (const std::exception& e) {
    code = kExitRunFailed;
    report.status = "failed";
    report.error = e.what();
  }
  if (code != kExitOk && code != kExitInterrupted) {
    log::error(report.error);
    if (links_) links_->stop(state_.tick, "run stopped: " + report.error);
  }
  try {
    if (links_) {
      report.dem = links_->dem().costs();
      report.fluid = links_->fluid().costs();
      report.traffic = links_->traffic();
      if (interphase_) {
        report.porosity_scheme = interphase_->porosity_scheme();
        report.floor_hits = interphase_->floor_hits();
      }
      recorder_.finish(state_, report);
    }
  } catch (const std::exception& e) {
    log::error("while saving the output: ", e.what());
    if (code == kExitOk) code = kExitRunFailed;
  }
  if (code == kExitOk)
    log::info("results in ", recorder_.out_dir(), "/run.h5 and ", recorder_.out_dir(),
              "/summary.json");
  if (code == kExitInterrupted)
    log::info("interrupted; ", report.checkpoints ? "continue with --resume " + recorder_.out_dir() : "no checkpoint was written");
  return code;
}

}  // namespace cgc::coupler
