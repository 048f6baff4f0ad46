#include "app/recorder.hpp"

#include "app/guards.hpp"

#include <cmath>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/motion.hpp"
#include "coupling/measure.hpp"
#include "coupling/statistics.hpp"
#include "plumbing/h5.hpp"
#include "plumbing/xdmf.hpp"

namespace cgc::coupler {
namespace {

using Json = nlohmann::ordered_json;

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Json vec(const Vec3& v) {
  return Json::array({v.x, v.y, v.z});
}

/// Writes `text` to `path` atomically: a temporary file, then a rename, so that a killed
/// run leaves the previous version whole. With `in_place_if_full`, a disk too full for the
/// temporary file is met by rewriting `path` in place within the space it already holds
/// (summary.json is first written with room to spare, so that the last word of a run that
/// filled its disk still fits).
void write_text(const std::string& text, const std::string& path, bool in_place_if_full = false) {
  const std::string tmp = path + ".tmp";
  std::string why;
  {
    errno = 0;
    std::ofstream f(tmp);
    if (f) {
      f << text;
      f.close();  // the write reaches the file system here (or fails: a full disk)
    }
    if (f && std::rename(tmp.c_str(), path.c_str()) == 0) return;
    why = std::strerror(errno);
    std::remove(tmp.c_str());
  }
  if (in_place_if_full) {
    const int fd = ::open(path.c_str(), O_WRONLY);
    struct stat st;
    if (fd >= 0 && ::fstat(fd, &st) == 0 && static_cast<std::size_t>(st.st_size) >= text.size() &&
        ::pwrite(fd, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size()) &&
        ::ftruncate(fd, static_cast<off_t>(text.size())) == 0) {
      ::close(fd);
      return;
    }
    if (fd >= 0) ::close(fd);
  }
  throw RunError("cannot write '" + tmp + "': " + why);
}

/// The room summary.json keeps from its first version on (see write_text) [bytes].
constexpr std::size_t kSummaryRoom = 16 * 1024;

}  // namespace

Recorder::Recorder(const Scene& scene, std::string out_dir)
    : scene_(scene),
      out_dir_(std::move(out_dir)),
      grid_(scene.grid()) {}

Recorder::~Recorder() = default;

double Recorder::run_wall() const { return wall_before_ < 0.0 ? -1.0 : wall_before_ + since(start_); }

void Recorder::start() {
  start_ = last_progress_ = Clock::now();
  write_running();
  run_ = std::make_unique<plumbing::RunFile>(out_dir_ + "/run.h5");
  run_->set_attribute("scene", scene_.text);
  run_->set_attribute("scene_hash", scene_.hash);
  run_->flush();  // a readable file from the start, whatever fails later
}

void Recorder::resume(const plumbing::RunFile::Continue& at, const std::vector<plumbing::XdmfFrame>& frames,
                      Tick from, double wall_before) {
  start_ = last_progress_ = Clock::now();
  first_tick_ = from;
  wall_before_ = wall_before;
  write_running();
  run_ = std::make_unique<plumbing::RunFile>(out_dir_ + "/run.h5", at);
  run_->set_attribute("scene", scene_.text);  // the resumed run's (run.duration may differ)
  run_->set_attribute("scene_hash", scene_.hash);
  frames_ = frames;
  write_index();
}

plumbing::RunFile::Continue Recorder::flush_for_checkpoint() {
  run_->flush();
  return {run_->rows("time"), run_->frames_written()};
}

void Recorder::write_running() const {
  Json j;
  j["status"] = "running";
  j["scene"] = scene_.name;
  j["scene_hash"] = scene_.hash;
  j["result_hash"] = scene_.result_hash;
  j["pid"] = static_cast<long long>(getpid());
  std::string text = j.dump(2) + "\n";
  text.resize(std::max(text.size(), kSummaryRoom), ' ');  // JSON allows trailing white space
  write_text(text, out_dir_ + "/summary.json");
}

void Recorder::write_index() const {
  write_text(plumbing::xdmf_document("run.h5", frames_, scene_.needs_fluid() ? &grid_ : nullptr),
             out_dir_ + "/run.xdmf");
}

void Recorder::set_time(const TimeBase& time, Tick end_tick) {
  time_ = time;
  end_tick_ = end_tick;
  run_->set_attribute("dem_time_step", time.dt);
  run_->set_attribute("coupling_interval", time.coupling_interval());
}

namespace {
// The entries of `a` (by particle id) of the particles still in the box.
template <typename T>
std::vector<T> present(const std::vector<T>& a, const std::vector<std::uint8_t>& removed) {
  std::vector<T> out;
  out.reserve(a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!removed[i]) out.push_back(a[i]);
  return out;
}

// The share of the particles awake at the DEM's last answer [-] (run.skip.sleep).
double awake_fraction(const DemState& p) {
  return p.position.empty() ? 0.0
                            : 1.0 - static_cast<double>(p.sleep.asleep) / static_cast<double>(p.position.size());
}
}  // namespace

double Recorder::rms_speed(const CouplerState& s) {
  // The simulated volume is 0 once a particle has left the box: its mass counts no more.
  return cgc::rms_speed(s.particles.velocity, [&](std::size_t i) { return s.density[i] * s.volume[i]; });
}

void Recorder::record(CouplerState& s, std::span<const Vec3> fluid_force) {
  const auto t0 = Clock::now();
  const DemState& p = s.particles;
  run_->append("time", time_.seconds(s.tick));
  run_->append("kinetic_energy", p.kinetic_energy);
  run_->append("max_overlap_ratio", p.max_overlap_ratio);
  run_->append("mean_contacts", p.mean_contacts);
  run_->append("bed_height", p.bed_height);
  run_->append("bulk_packing_fraction", p.bulk_packing_fraction);
  if (scene_.run.skip.sleep) run_->append("awake_fraction", awake_fraction(p));
  if (scene_.open_domain()) {
    run_->append("particles_removed", static_cast<double>(p.removed_total));
    run_->append("mass_removed", p.removed_mass);
  }
  if (scene_.needs_fluid()) {
    run_->append("pressure_iterations", static_cast<double>(s.gas.iterations));
    const double g = coupling::probe_pressure_gradient(
        grid_, s.gas.pressure, scene_.measure.probe_low, scene_.measure.probe_high);
    run_->append("bed_pressure_gradient", g);
    const double drop = coupling::domain_pressure_drop(grid_, s.gas.pressure);
    run_->append("bed_pressure_drop", drop);
    // Nothing moved since the last row (a sleeping bed): the particles' figures are the
    // last row's, to the bit, without a pass over them.
    const bool same = p.unchanged() && p.newly_removed.empty() && !s.series.porosity.empty();
    const double eps = same ? s.series.porosity.back()
                            : coupling::slab_porosity(grid_, p.position, s.volume, scene_.measure.probe_low,
                                                      scene_.measure.probe_high);
    run_->append("bed_porosity", eps);
    s.series.porosity.push_back(eps);
    s.series.rms_speed.push_back(same ? s.series.rms_speed.back() : rms_speed(s));
    s.series.pressure_gradient.push_back(g);
    s.series.pressure_drop.push_back(drop);
    s.series.time.push_back(time_.seconds(s.tick));
    s.series.bed_height.push_back(p.bed_height);
  }
  for (long long id : scene_.output.track) {
    const auto i = static_cast<std::size_t>(id);
    const std::string base = "particle_" + std::to_string(id);
    run_->append(base + "/position", p.position[i]);
    run_->append(base + "/velocity", p.velocity[i]);
    run_->append(base + "/fluid_force", fluid_force.empty() ? Vec3{} : fluid_force[i]);
  }
  s.costs.output += since(t0);
}

void Recorder::write_frame(CouplerState& s) {
  const auto t0 = Clock::now();
  // A write that fails for want of space can leave an HDF5 file unreadable: stop before,
  // while run.h5 holds every frame so far, when the disk lacks room for this frame twice
  // over (its data, the series rows since the last one, and the file's own bookkeeping).
  const double per_particle = 7.0 * sizeof(double), per_cell = 5.0 * sizeof(double);
  const double frame = per_particle * static_cast<double>(s.particles.position.size()) +
                       (scene_.needs_fluid() ? per_cell * static_cast<double>(grid_.cells()) : 0.0) +
                       64.0 * sizeof(double) * static_cast<double>(s.coupling_steps + 1 - rows_at_last_frame_);
  check_space(out_dir_ + "/run.h5", 2.0 * frame + 65536.0);
  rows_at_last_frame_ = s.coupling_steps + 1;
  // A frame shows the particles in the box: those removed (an open domain) are left out.
  const std::vector<std::uint8_t>& gone = s.particles.removed;
  std::vector<Vec3> x, v;
  std::vector<double> r;
  if (!gone.empty()) {
    x = present(s.particles.position, gone);
    v = present(s.particles.velocity, gone);
    r = present(s.particles.radius, gone);
  }
  const plumbing::FrameParticles p = gone.empty()
                                         ? plumbing::FrameParticles{s.particles.position, s.particles.velocity, s.particles.radius}
                                         : plumbing::FrameParticles{x, v, r};
  const plumbing::FrameFields f{grid_.nx,   grid_.ny,       grid_.nz,
                                s.porosity, s.gas.velocity, s.gas.pressure};
  const double t = time_.seconds(s.tick);
  run_->write_frame(run_->frames_written(), t, p, &f);
  // The index after the frame it names, so that every frame it names is on disk.
  frames_.push_back({t, p.radius.size()});
  write_index();
  s.costs.output += since(t0);
}

void Recorder::check_space(const std::string& file, double bytes) const {
  struct statvfs fs;
  if (::statvfs(out_dir_.c_str(), &fs) != 0) return;  // not knowable here: the writes will tell
  const double free = static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize);
  if (free < bytes) {
    run_->abandon();  // as on disk now: every frame and row before this one
    throw RunError("cannot write '" + file + "': No space left on device (" + std::to_string(free / 1e3) +
                   " kB free, the next write needs about " + std::to_string(bytes / 1e3) +
                   " kB; the file holds everything written before)");
  }
}

void Recorder::write_bed(const CouplerState& s) const {
  plumbing::RunFile bed(out_dir_ + "/bed.h5");
  bed.set_attribute("scene", scene_.text);
  bed.set_attribute("time", time_.seconds(s.tick));
  // The bed left in the box: a particle removed through an open face is not in it.
  const DemState& p = s.particles;
  const std::vector<std::uint8_t>& gone = p.removed;
  auto kept = [&](const auto& a) { return gone.empty() ? a : present(a, gone); };
  const std::vector<Vec3> x = kept(p.position), v = kept(p.velocity);
  const std::vector<double> r = kept(p.radius), df = kept(s.fine_diameter), rho = kept(s.density);
  const std::uint64_t n = x.size();
  if (n > 0) {
    bed.write("/particles/position", &x.data()->x, {n, 3});
    bed.write("/particles/velocity", &v.data()->x, {n, 3});
    if (p.angular_velocity.size() == p.position.size()) {
      const std::vector<Vec3> w = kept(p.angular_velocity);
      bed.write("/particles/angular_velocity", &w.data()->x, {n, 3});
    }
    bed.write("/particles/radius", r.data(), {n});
    bed.write("/particles/fine_diameter", df.data(), {n});
    bed.write("/particles/density", rho.data(), {n});
  }
}

void Recorder::progress(const CouplerState& s, bool final) {
  const auto now = Clock::now();
  if (!final && std::chrono::duration<double>(now - last_progress_).count() < 2.0) return;
  last_progress_ = now;
  const double wall = since(start_);
  const double t = time_.seconds(s.tick), t_end = time_.seconds(end_tick_);
  // The steps of this process only: a resumed run's wall clock starts at its checkpoint.
  const double rate = wall > 0 ? static_cast<double>(s.tick - first_tick_) / wall : 0.0;
  const double eta = rate > 0 ? static_cast<double>(end_tick_ - s.tick) / rate : 0.0;
  char line[240];
  const int used = std::snprintf(line, sizeof line,
                                 "t = %.4g / %.4g s (%3.0f%%)  %.0f DEM steps/s  wall %.1f s  ETA %.1f s", t,
                                 t_end, 100.0 * t / t_end, rate, wall, eta);
  if (scene_.run.skip.sleep && !s.particles.position.empty() && used > 0 &&
      static_cast<std::size_t>(used) < sizeof line)
    std::snprintf(line + used, sizeof line - static_cast<std::size_t>(used), "  awake %.1f%%",
                  100.0 * awake_fraction(s.particles));
  if (scene_.open_domain() && used > 0 && static_cast<std::size_t>(used) < sizeof line) {
    const std::size_t at = std::strlen(line);
    std::snprintf(line + at, sizeof line - at, "  removed %lld", s.particles.removed_total);
  }
  log::info(line);
}

void Recorder::finish(const CouplerState& s, const RunReport& report) {
  // The summary is written whatever happens to run.h5 (a full disk): then it says why.
  RunReport r = report;
  std::string output_error;
  try {
    if (run_) run_->flush();
  } catch (const std::exception& e) {
    output_error = e.what();
    if (r.status == "ok" || r.status == "interrupted") {
      r.status = "failed";
      r.error = output_error;
    }
  }
  const double wall = since(start_);
  // Decoding happens inside the waits; encoding and sending outside them.
  const double messaging = std::max(0.0, r.dem.wait_seconds + r.fluid.wait_seconds -
                                             (r.dem.compute_seconds + r.fluid.compute_seconds)) +
                           r.traffic.encode_seconds;
  const DemState& p = s.particles;
  const bool fluid = scene_.needs_fluid();
  const double n = static_cast<double>(p.position.size());
  Json j;
  j["status"] = r.status;
  if (!r.error.empty()) j["error"] = r.error;
  if (r.resumed_from >= 0.0) {
    // wall_seconds: the whole run's, the processes before this one included (the wall time
    // they took to reach the checkpoint), or this process's where that is not known
    // (wall_seconds_before null: a checkpoint of an older coupler).
    j["resumed_from_time"] = r.resumed_from;
    j["wall_seconds_before"] = wall_before_ >= 0.0 ? Json(wall_before_) : Json(nullptr);
  }
  if (r.checkpoints > 0) j["checkpoint"] = {{"file", "checkpoint.h5"}, {"time", r.checkpoint_time}, {"written", r.checkpoints}};
  j["scene"] = scene_.name;
  j["scene_hash"] = scene_.hash;
  j["result_hash"] = scene_.result_hash;
  j["wall_seconds"] = wall_before_ >= 0.0 ? wall_before_ + wall : wall;
  j["sim_seconds"] = time_.seconds(s.tick);
  j["particles"] = p.position.size();
  if (scene_.open_domain())
    j["removed"] = {{"particles", p.removed_total},
                    {"mass", p.removed_mass},
                    {"mass_fraction", s.total_mass > 0.0 ? p.removed_mass / s.total_mass : 0.0}};
  j["dem_steps"] = s.tick;
  j["dem_time_step"] = time_.dt;
  j["coupling_interval"] = time_.seconds(s.interval.ticks(time_.ticks_per_coupling));
  if (scene_.coupling.adaptive)
    j["automatic_interval"] = {{"max_interval", time_.coupling_interval()},
                               {"start", time_.seconds(IntervalState::ticks(time_.ticks_per_coupling, s.interval.start_level))},
                               {"end", time_.seconds(s.interval.ticks(time_.ticks_per_coupling))},
                               {"shortest", time_.seconds(IntervalState::ticks(time_.ticks_per_coupling, kIntervalLevels))},
                               {"halvings", s.interval.halvings},
                               {"restores", s.interval.restores}};
  j["coupling_steps"] = s.coupling_steps;
  j["drag_law"] = scene_.coupling.drag_law;
  j["gas"] = {{"density", scene_.gas.density}, {"viscosity", scene_.gas.viscosity}};
  j["gravity"] = vec(scene_.dem.gravity);
  j["particle_steps_per_second"] = wall > 0 ? static_cast<double>(s.tick - first_tick_) * n / wall : 0.0;
  j["bed_height"] = p.bed_height;
  j["bulk_packing_fraction"] = p.bulk_packing_fraction;
  j["mean_contacts"] = p.mean_contacts;
  j["max_overlap_ratio"] = p.max_overlap_ratio;
  j["rms_speed"] = rms_speed(s);
  if (scene_.run.settle_speed > 0.0) j["settled"] = s.stop.reason == "settled";
  if (fluid) {
    j["coupling"] = {{"porosity_scheme", r.porosity_scheme},
                     {"porosity_floor_hits", r.floor_hits},
                     {"min_porosity_before_floor", s.stats.min_porosity},
                     {"worst_momentum_residual", s.stats.worst_momentum_residual},
                     {"worst_solid_volume_residual", s.stats.worst_volume_residual}};
    const double steps = static_cast<double>(s.coupling_steps);
    j["pressure_solve"] = {
        {"mean_iterations",
         s.coupling_steps ? static_cast<double>(s.stats.iterations_sum) / steps : 0.0},
        {"max_iterations", s.stats.iterations_max},
        {"max_final_residual", s.stats.residual_max}};
  }
  if (!s.series.pressure_gradient.empty()) {
    // Means (and the pressure's standard deviations) over the second half of the run
    // (PAPER.md: time mean with one standard deviation).
    const double end = time_.seconds(s.tick);
    const auto half = [&](const std::vector<double>& x) {
      return coupling::second_half(s.series.time, x, end);
    };
    const auto mean_std = [&](const std::string& key, const std::vector<double>& x) {
      const std::vector<double> kept = half(x);
      j[key + "_mean"] = coupling::mean(kept);
      j[key + "_std"] = coupling::sample_std(kept);
      return kept;
    };
    const std::vector<double> g = mean_std("dpdy", s.series.pressure_gradient);
    // The precision of that mean: batch means over the same samples (coupling/statistics.hpp).
    const coupling::MeanEstimate ge = coupling::estimate_mean(g, sample_spacing(s, time_, scene_.coupling.adaptive));
    j["dpdy_sem"] = ge.standard_error;
    j["dpdy_correlation_time"] = ge.correlation_time;
    mean_std("pressure_drop", s.series.pressure_drop);
    j["bed_porosity"] = coupling::mean(half(s.series.porosity));
    // A lift-off indicator: a fixed bed is still, a fluidised one stirs.
    j["rms_speed_mean"] = coupling::mean(half(s.series.rms_speed));
    j["initial_bed_porosity"] = s.series.porosity.front();
    j["inflow_velocity"] = scene_.gas.inflow_schedule.empty()
                               ? scene_.gas.inflow_velocity
                               : scene_.gas.inflow_schedule.back().second;
    // The bed's represented diameter and density (means).
    j["fine_diameter"] = coupling::mean(s.fine_diameter);
    j["particle_density"] = coupling::mean(s.density);
    j["bed_height_growth"] = p.bed_height - s.initial_bed_height;
    j["probes"] = {scene_.measure.probe_low, scene_.measure.probe_high};
  }
  if (scene_.run.stop_when.enabled) {
    const auto& rule = scene_.run.stop_when;
    Json& stop = j["stop"];
    stop["reason"] = s.stop.reason;
    stop["time"] = time_.seconds(s.tick);
    stop["precision_reached"] = s.stop.precision_reached;
    stop["tolerance"] = rule.tolerance;
    for (const std::string& name : rule.series) {
      const coupling::StopCheck c = coupling::describe_known(s.series.named(name), sample_spacing(s, time_, scene_.coupling.adaptive),
                                                             stop_rule(scene_));
      const coupling::MeanEstimate& e = c.estimate;
      stop["series"][name] = {{"known", c.known},
                              {"mean", e.mean},
                              {"standard_error", e.standard_error},
                              {"relative_standard_error", e.mean != 0.0 ? e.standard_error / std::fabs(e.mean) : 0.0},
                              {"transient_end_time", c.transient_end_time},
                              {"correlation_time", e.correlation_time},
                              {"effective_samples", e.effective_samples},
                              {"samples", e.samples}};
    }
  }
  {
    // What was skipped, and what it saved: the slept particle-steps at the DEM's mean cost
    // of an awake one (an upper bound: a sleeping particle next to an awake one still costs
    // a little).
    const DemState::Sleep& z = p.sleep;
    const double all = static_cast<double>(s.tick) * n;
    const double slept = static_cast<double>(z.particle_steps_slept);
    const double awake = all - slept;
    const double dem_saved = awake > 0.0 ? r.dem.compute_seconds / awake * slept : 0.0;
    Json& k = j["skipped"];
    k["sleep"] = scene_.run.skip.sleep;
    k["particle_steps_slept"] = z.particle_steps_slept;
    k["slept_fraction"] = all > 0.0 ? slept / all : 0.0;
    k["asleep_at_end"] = z.asleep;
    k["sleeps"] = z.sleeps;
    k["wakes"] = z.wakes;
    k["dem_steps_all_asleep"] = z.steps_all_asleep;
    k["dem_answers"] = {{"partial", s.skipped.partial_states},
                        {"unchanged", s.skipped.unchanged_states},
                        {"particles_not_sent", s.skipped.particles_not_sent},
                        {"bytes_not_sent", static_cast<double>(s.skipped.particles_not_sent) * 6.0 * sizeof(double)}};
    k["mappings"] = {{"skipped", s.skipped.mappings},
                     {"partial", s.skipped.partial_mappings},
                     {"particles_not_remapped", s.skipped.particles_not_remapped}};
    k["estimated_dem_seconds_saved"] = dem_saved;
    k["steady_gas"] = scene_.run.skip.steady_gas;
    k["fluid_steps_held"] = s.skipped.fluid_steps_held;
    k["quiet_coupling_steps"] = s.quiet_steps;
    k["particle_forces_kept"] = s.skipped.forces_kept;
    k["last_gas_change"] = s.hold.change;
  }
  if (fluid)  // where the cells of run.h5's fields lie
    j["grid"] = {
        {"cells", {grid_.nx, grid_.ny, grid_.nz}}, {"lo", vec(grid_.lo)}, {"hi", vec(grid_.hi)}};
  // Of this process, as its wall time and the services' costs in r (a resumed run's state
  // carries the costs of the processes before it).
  const double mapping = s.costs.mapping - costs_before_.mapping, forces = s.costs.forces - costs_before_.forces,
               output = s.costs.output - costs_before_.output;
  Json share = Json::object();
  if (wall > 0) {
    share = {{"dem", r.dem.compute_seconds / wall}, {"fluid", r.fluid.compute_seconds / wall},
             {"mapping", mapping / wall},           {"forces", forces / wall},
             {"output", output / wall},             {"messaging", messaging / wall}};
  }
  j["wall_share"] = share;
  if (s.coupling_steps > steps_before_) {  // the cost of one coupling step, by part
    const double per = 1e3 / static_cast<double>(s.coupling_steps - steps_before_);
    j["per_step_ms"] = {{"dem", r.dem.compute_seconds * per},
                        {"fluid", r.fluid.compute_seconds * per},
                        {"mapping", mapping * per},
                        {"forces", forces * per},
                        {"messaging", messaging * per},
                        {"waiting_for_dem", r.dem.wait_seconds * per},
                        {"waiting_for_fluid", r.fluid.wait_seconds * per}};
  }
  j["messaging"] = {{"messages_sent", r.traffic.messages_sent},
                    {"messages_received", r.traffic.messages_received},
                    {"bytes_sent", r.traffic.bytes_sent},
                    {"bytes_received", r.traffic.bytes_received},
                    {"seconds", messaging}};
  if (!scene_.output.track.empty() && !p.velocity.empty()) {
    Json& tracked = j["tracked"];
    for (long long id : scene_.output.track) {
      const auto i = static_cast<std::size_t>(id);
      tracked[std::to_string(id)] = {{"diameter", 2.0 * p.radius[i]},
                                     {"fine_diameter", s.fine_diameter[i]},
                                     {"density", s.density[i]},
                                     {"final_position", vec(p.position[i])},
                                     {"final_velocity", vec(p.velocity[i])}};
    }
  }
  write_text(j.dump(2) + "\n", out_dir_ + "/summary.json", /*in_place_if_full=*/true);
  if (!output_error.empty()) throw RunError(output_error);
}

}  // namespace cgc::coupler
