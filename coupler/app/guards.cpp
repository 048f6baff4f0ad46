#include "app/guards.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "core/grid.hpp"
#include "core/log.hpp"
#include "core/sphere.hpp"
#include "core/spring_dashpot.hpp"
#include "core/text.hpp"
#include "coupling/drag.hpp"
#include "coupling/mapping.hpp"

namespace cgc::coupler {
namespace {

std::string num(double v) { return short_text(v); }

/// The fastest superficial inflow of the run [m/s].
double peak_inflow(const Scene& s) {
  double v = s.gas.inflow_velocity;
  for (const auto& [t, u] : s.gas.inflow_schedule) v = std::max(v, u);
  return v;
}


/// Rounds to 3 significant digits, away from the limit (a value that passes stays passing):
/// down, or up with `up`.
double round3(double v, bool up = false) {
  if (!(v > 0.0) || !std::isfinite(v)) return v;
  const double p = std::pow(10.0, std::floor(std::log10(v)) - 2.0);
  return (up ? std::ceil(v / p) : std::floor(v / p)) * p;
}
double round_down(double v) { return round3(v); }

/// "key <= X unit": the value of `key` (now `now`) at which a criterion proportional to
/// it falls to `target` (`power`: value ~ key^power).
std::string scaled(const std::string& key, double now, double value, double target, double power,
                   const char* unit) {
  const double at = now * std::pow(target / value, 1.0 / power);
  return key + (power > 0 ? " <= " : " >= ") + num(round3(at, power < 0)) + unit;
}

/// The terminal velocity [m/s] of particle `p` falling through still gas at `g` [m/s^2]:
/// the slip w at which beta_f(d_f, eps = 1, w) w = m_f g (1 - rho_g / rho_s), by bisection
/// (a coarse grain falls like its fine one, coarse_grain.hpp); infinity in vacuum.
double terminal_velocity(const ParticleSpec& p, const coupling::DragLaw& law, const coupling::GasProps& gas,
                         double g) {
  const double m_f = sphere_mass(p.density, 0.5 * p.fine_diameter);
  const double weight = m_f * g * (1.0 - gas.density / p.density);
  if (!(weight > 0.0)) return 0.0;
  auto drag = [&](double w) { return law.beta_p({p.fine_diameter, 1.0, w}, gas) * w; };
  double lo = 0.0, hi = 1.0;
  while (drag(hi) < weight && hi < 1e6) hi *= 2.0;
  for (int i = 0; i < 60; ++i) (drag(0.5 * (lo + hi)) < weight ? lo : hi) = 0.5 * (lo + hi);
  return hi;
}

/// The fastest impact to expect: the fastest start speed, the peak inflow (the gas carries
/// grains up to about its superficial speed), and a fall through the whole box along
/// gravity, limited by the terminal velocity in the gas (a grain may be thrown up to the
/// lid and fall back), with the scene's drag `law` in its `gas`. Returns the speed and says
/// how it was found in `why`.
double impact_speed(const Scene& s, const GuardInputs& in, const coupling::DragLaw& law,
                    const coupling::GasProps& gas, std::string& why) {
  const double g = norm(s.dem.gravity);
  double height = 0.0;  // the box's extent along gravity
  for (int k = 0; k < 3; ++k) height += std::abs(s.dem.gravity[k]) / (g > 0.0 ? g : 1.0) * (s.box_hi[k] - s.box_lo[k]);
  double fall = std::sqrt(2.0 * g * height);
  if (s.needs_fluid() && g > 0.0) {
    double terminal = 0.0;
    const ParticleSpec* last = nullptr;
    for (const ParticleSpec& p : s.particles) {  // beds hold few kinds of grain: skip repeats
      if (last && p.fine_diameter == last->fine_diameter && p.density == last->density) continue;
      terminal = std::max(terminal, terminal_velocity(p, law, gas, g));
      last = &p;
    }
    fall = std::min(fall, terminal);
  }
  const double v0 = s.needs_fluid() ? peak_inflow(s) : 0.0;
  const double speed = std::max({in.max_speed, fall, v0});
  why = num(speed) + " m/s (the fastest of the start speeds " + num(in.max_speed) + ", a fall through the box's " +
        num(height) + " m" + (s.needs_fluid() ? " at most at the terminal velocity" : "") + ", " + num(fall) +
        ", and the peak inflow " + num(v0) + ")";
  return speed;
}

}  // namespace

std::string Criterion::line() const {
  std::ostringstream o;
  o << quantity << " = " << num(value) << " (warn above " << num(warn);
  if (limit > 0.0) o << ", refused above " << num(limit);
  o << "; " << key << "): " << basis;
  if (warns() && !pass.empty()) o << "; passes at " << pass;
  return o.str();
}

InputError Criterion::refusal() const {
  return InputError(key, quantity + " is " + num(value) + ", above its limit " + num(limit) +
                             (pass.empty() ? "" : "; passes at " + pass));
}

GuardInputs estimate_inputs(const Scene& s) {
  GuardInputs in;
  in.interval = s.coupling.interval;
  double volume = 0.0, top = s.box_lo.y, m_min = 0.0;
  for (const ParticleSpec& p : s.particles) {
    const double r = 0.5 * p.diameter;
    volume += sphere_volume(r);
    top = std::max(top, p.position.y + r);
    const double m = sphere_mass(p.density, r);
    m_min = m_min == 0.0 ? m : std::min(m_min, m);
    in.max_speed = std::max(in.max_speed, norm(p.velocity));
  }
  const double height = top - s.box_lo.y;
  const double area = (s.box_hi.x - s.box_lo.x) * (s.box_hi.z - s.box_lo.z);
  in.packing = height > 0.0 ? std::min(1.0, volume / (area * height)) : 0.0;
  if (s.dem.contact_law == "linear_spring_dashpot" && m_min > 0.0) {
    const double k = s.dem.contact_k_n();
    in.contact_time = spring_dashpot::contact_time(k, s.dem.restitution, 0.5 * m_min);
    in.stable_step = spring_dashpot::stable_step(k, s.dem.k_t_ratio, s.dem.restitution, m_min);
    in.dt = s.dem.time_step > 0.0 ? s.dem.time_step : s.dem.time_step_fraction * in.contact_time;
    in.step_source = "the linear spring-dashpot's closed forms (the DEM fits its step to the interval at the start)";
  }
  return in;
}

GuardInputs run_inputs(const Scene& s, const DemStep& step, const DemState& p, double interval) {
  GuardInputs in = estimate_inputs(s);  // the speeds of the scene's particles
  in.dt = step.time_step;
  in.contact_time = step.contact_time;
  in.stable_step = step.stable_time_step;
  in.step_source = "the DEM's answer";
  in.interval = interval;
  in.packing = p.bulk_packing_fraction;
  return in;
}

std::vector<Criterion> assess(const Scene& s, const GuardInputs& in) {
  std::vector<Criterion> out;
  const coupling::DragLaw law = coupling::drag_laws().make(s.coupling.drag_law, "coupling.drag_law");
  const coupling::GasProps props{s.gas.density, s.gas.viscosity};
  std::string impact_why;
  const double impact = impact_speed(s, in, law, props, impact_why);
  const bool gas = s.needs_fluid();
  const double v0 = gas ? peak_inflow(s) : 0.0;
  const double eps_bed = std::clamp(1.0 - in.packing, 0.05, 1.0);
  const double dt_couple = in.interval;

  if (in.contact_time > 0.0) {
    Criterion c{"DEM step / contact time", in.dt / in.contact_time, 0.1, in.stable_step / in.contact_time,
                s.dem.time_step > 0.0 ? "dem.time_step" : "dem.time_step_fraction", "", "", false};
    c.basis = "t_c = " + num(in.contact_time) + " s of the lightest pair, from " + in.step_source +
              "; the limit is the stable step of a dense packing (" + num(in.stable_step) +
              " s); below 0.1 the bed's answer does not move (docs/STABILITY.md)";
    c.pass = s.dem.time_step > 0.0 ? "dem.time_step <= " + num(round_down(0.1 * in.contact_time)) + " s"
                                   : "dem.time_step_fraction <= 0.1";
    out.push_back(c);

    // The deepest impact: a grain onto a wall (m_eff = m) at the impact speed; overlap / d
    // grows as sqrt(m) / d, so the worst grain is found over all.
    double worst = 0.0;
    for (const ParticleSpec& p : s.particles) {
      const double m = sphere_mass(p.density, 0.5 * p.diameter);
      worst = std::max(worst, spring_dashpot::peak_overlap(s.dem.contact_k_n(), s.dem.restitution, m, impact) / p.diameter);
    }
    Criterion o{"peak overlap / diameter", worst, kImpactOverlapWarn, kImpactOverlapLimit, "dem.stiffness", "", "", false};
    o.basis = "a head-on wall impact at " + impact_why;
    o.pass = scaled("dem.stiffness", s.dem.k_n, worst, o.warn, -0.5, " N/m");
    out.push_back(o);
  }

  if (s.saved_bed_stiffness > 0.0) {
    // A saved bed keeps the overlaps of the stiffness it settled at: at k times that, each
    // contact pushes with k times the force that held it, and the bed pops (stiffer) or
    // sinks (softer) at the start before it re-packs; what the run then measures is that
    // restart (docs/STABILITY.md, the contact map: +5% on the fixed-bed gradient at 10x).
    const double ratio = std::max(s.dem.k_n / s.saved_bed_stiffness, s.saved_bed_stiffness / s.dem.k_n);
    Criterion r{"stiffness against the saved bed's", ratio, 2.0, 0.0, "dem.stiffness", "", "", false};
    r.basis = "particles.file was settled at dem.stiffness = " + num(s.saved_bed_stiffness) + " N/m, this run has " +
              num(s.dem.k_n) + " N/m (the larger over the smaller)";
    r.pass = "dem.stiffness = " + num(s.saved_bed_stiffness) + " N/m, or a bed settled again at this stiffness";
    out.push_back(r);
  }

  if (gas) {
    const Grid grid = s.grid();
    const Vec3 h = grid.spacing();
    const double h_min = std::min({h.x, h.y, h.z});
    const double nu = s.gas.viscosity / s.gas.density;
    const double visc = 2.0 * nu * (1.0 / (h.x * h.x) + 1.0 / (h.y * h.y) + 1.0 / (h.z * h.z));
    // The gas leaves the bed at its interstitial speed v0 / eps and meets no drag in the
    // freeboard just above it (and in bubbles): there the explicit terms of the gas step
    // grow once dt (v0 / (eps h_y) + 2 nu sum 1/h^2) > 1 (fluid_service/fluid/momentum.cpp,
    // the growth factor its own guard stops at). On the 6 mm bed the gas stopped at 1.5
    // (0.8 m/s, 8 ms) and 1.7 (1.8 m/s, 4 ms) and ran at 0.75 and 0.85 (docs/STABILITY.md).
    const double rate = v0 / (eps_bed * h.y) + visc;
    Criterion f{"gas CFL (interstitial)", dt_couple * rate, 0.5, 1.0, "coupling.interval", "", "", true};
    f.basis = "interval x (v0 / (eps h_y) + 2 nu sum 1/h^2) with v0 = " + num(v0) + " m/s, the bed's porosity eps = " +
              num(eps_bed) + ", h_y = " + num(h.y) + " m; the gas step's growth factor passes 1 above 1";
    f.pass = "coupling.interval <= " + num(round_down(f.warn / rate)) + " s";
    out.push_back(f);

    Criterion t{"particle travel per interval / cell", dt_couple * impact / h_min, 0.5, 0.0, "coupling.interval", "", "", true};
    t.basis = "interval x " + num(impact) + " m/s (the impact speed above) / the smallest cell " + num(h_min) +
              " m: the porosity and drag lag the grains by this fraction of a cell";
    t.pass = "coupling.interval <= " + num(round_down(0.5 * h_min / impact)) + " s";
    out.push_back(t);

    // The drag relaxation time of the fine grain (a coarse grain relaxes like it,
    // coarse_grain.hpp): tau_p = m_f / beta_f at the bed's porosity and the slip of a
    // grain at rest in the interstitial gas. A force held over an interval relaxes the
    // slip by interval / tau_p: beyond 1 it overshoots, beyond 2 it grows.
    double tau = std::numeric_limits<double>::infinity();
    for (const ParticleSpec& p : s.particles) {
      const double m_f = sphere_mass(p.density, 0.5 * p.fine_diameter);
      const double beta = law.beta_p({p.fine_diameter, eps_bed, v0 / eps_bed}, props);
      if (beta > 0.0) tau = std::min(tau, m_f / beta);
    }
    if (std::isfinite(tau)) {
      const bool lin = s.coupling.linearised_drag;
      const double step = lin ? in.dt : dt_couple;
      Criterion r{lin ? "DEM step / tau_p (linearised drag)" : "coupling interval / tau_p", step / tau, 1.0, 2.0,
                  lin ? "dem.time_step_fraction" : "coupling.interval", "", "", !lin};
      r.basis = "tau_p = m_f / beta_f = " + num(tau) + " s (" + s.coupling.drag_law + " at eps = " + num(eps_bed) +
                ", slip " + num(v0 / eps_bed) + " m/s); a drag held over the step relaxes the slip by this: beyond 2 it grows";
      r.pass = lin ? "a DEM step <= " + num(round_down(tau)) + " s" : "coupling.interval <= " + num(round_down(tau)) + " s or coupling.linearised_drag: true";
      out.push_back(r);
    }

    double d_max = 0.0;
    for (const ParticleSpec& p : s.particles) d_max = std::max(d_max, p.diameter);
    const std::string scheme =
        s.coupling.porosity_scheme == "auto" ? coupling::recommended_scheme(grid, d_max) : s.coupling.porosity_scheme;
    const double ratio = grid.cell_volume() / sphere_volume(0.5 * d_max);
    // Reported as particle volume / cell volume, so that larger is worse like the others.
    const bool centre = scheme == "centre";
    Criterion v{"particle volume / cell volume (" + scheme + " porosity)", 1.0 / ratio, centre ? 0.1 : 1.0,
                centre ? 1.0 : 0.0, centre ? "coupling.porosity_scheme" : "fluid.cells", "", "", false};
    v.basis = "the largest grain (" + num(d_max) + " m) against a cell: a cell holds " + num(ratio) +
              " of them; the centre scheme puts a whole grain in one cell";
    v.pass = centre ? "coupling.porosity_scheme: smoothed" : "fewer fluid.cells";
    out.push_back(v);

    if (in.floor_hits >= 0.0) {
      // Where the floor acts, the mapped porosity is not the bed's: the bed's drag there is
      // that of porosity coupling.porosity_floor (the coarse-cell map: +5.6-7.7% at 0.8% of
      // the cells; the floor map: -11% at 6.3%, -31% and -65% at 43%, all "ok" before this).
      const double cells = static_cast<double>(grid.cells());
      const std::string other = centre ? "coupling.porosity_scheme" : "fluid.cells";
      const std::string other_pass = centre ? "coupling.porosity_scheme: smoothed or divided, or fewer fluid.cells "
                                              "(larger cells)"
                                            : "fewer fluid.cells (larger cells)";
      Criterion fh{"porosity floor share at the start", in.floor_hits / cells, 0.0, kFloorShareLimit, other,
                   other_pass, "", false};
      // What passes: a lower floor, when one in the key's range (0, 1) does; else the scheme
      // or the cells. A refusal names the floor at which at most the limit's share is
      // floored, a warning the one at which none is. Under the centre scheme the scheme
      // passes too, and is named beside it: on cells of about one grain volume the floor
      // that passes is the porosity a single grain leaves its cell (0.095 at 0.5 cm for
      // 6 mm grains), itself no porosity of the bed (docs/STABILITY.md "The porosity floor").
      const double at = fh.refused() ? in.floor_passing : in.floor_lowest;
      if (round_down(at) > 0.0 && at < 1.0) {
        fh.key = "coupling.porosity_floor";
        fh.pass = "coupling.porosity_floor <= " + num(round_down(at)) +
                  (centre ? ", or coupling.porosity_scheme: smoothed or divided" : "");
      }
      fh.basis = "the share of the first mapping's " + num(cells) + " cells whose porosity (" + scheme +
                 ") fell below coupling.porosity_floor = " + num(s.coupling.porosity_floor) + ": " +
                 num(in.floor_hits) + " cells, the lowest " + num(in.floor_lowest) +
                 "; above " + num(kFloorShareLimit) + " the gas flows through a porosity the particles do not have";
      out.push_back(fh);
    }
  }
  return out;
}

void enforce(const std::vector<Criterion>& criteria) {
  const Criterion* refused = nullptr;
  for (const Criterion& c : criteria) {
    if (c.refused()) {
      log::error("guard: ", c.line());
      if (!refused) refused = &c;
    } else if (c.warns()) {
      log::warn("guard: ", c.line());
    } else {
      log::info("guard: ", c.line());
    }
  }
  if (refused) throw refused->refusal();
}

int start_level(const Scene& s, GuardInputs in) {
  for (int level = 0; level < kIntervalLevels; ++level) {
    in.interval = s.coupling.max_interval / static_cast<double>(1 << level);
    bool calm = true;
    for (const Criterion& c : assess(s, in)) calm = calm && !(c.interval_bound && c.warns());
    if (calm) return level;
  }
  return kIntervalLevels;
}

RunWatch::RunWatch(const Scene& scene) : scene_(scene), grid_(scene.grid()) {
  const Vec3 h = grid_.spacing();
  h_min_ = std::min({h.x, h.y, h.z});
}

Watched RunWatch::check(CouplerState& state, std::size_t step, double time, double interval) {
  Watched w;
  const DemState& p = state.particles;
  auto where = [&] {
    std::ostringstream o;
    o << "coupling step " << step << " (t = " << time << " s)";
    return o.str();
  };
  const auto check_particle = [&](std::size_t i) {
    if (!p.removed.empty() && p.removed[i]) return;  // left through an open face, held as it left
    const Vec3& x = p.position[i];
    const Vec3& v = p.velocity[i];
    if (!finite(x) || !finite(v)) {
      std::ostringstream o;
      o << "non-finite particle " << i << " at " << where() << ": position (" << x.x << ", " << x.y << ", " << x.z
        << ") m, velocity (" << v.x << ", " << v.y << ", " << v.z << ") m/s";
      throw RunError(o.str());
    }
    for (int k = 0; k < 3; ++k)
      for (int side = 0; side < 2; ++side) {
        const bool out = side == 0 ? x[k] < scene_.box_lo[k] : x[k] > scene_.box_hi[k];
        if (out && scene_.dem.walls[static_cast<std::size_t>(2 * k + side)]) {
          std::ostringstream o;
          o << "particle " << i << " went through the wall " << kWallKeys[static_cast<std::size_t>(2 * k + side)] << " at " << where()
            << ": its centre is at (" << x.x << ", " << x.y << ", " << x.z << ") m, moving at " << norm(v)
            << " m/s (a contact too soft for the impact: raise dem.stiffness or lower the DEM step)";
          throw RunError(o.str());
        }
      }
    const double speed = norm(v);
    if (speed * interval / h_min_ > w.travel) {
      w.travel = speed * interval / h_min_;
      w.particle = i;
    }
  };
  if (p.partial) {
    for (std::uint32_t i : p.changed) check_particle(i);
  } else {
    for (std::size_t i = 0; i < p.position.size(); ++i) check_particle(i);
  }
  const double overlap = p.max_overlap_ratio;
  if (overlap > kOverlapLimit || !std::isfinite(overlap)) {
    std::ostringstream o;
    o << "the largest contact overlap is " << overlap << " of a diameter (particle " << p.max_overlap_particle
      << ") at " << where() << ", above the limit " << kOverlapLimit
      << " (the contact law holds small overlaps only; dem.stiffness too low for the impacts)";
    if (std::isfinite(overlap))  // the overlap of a given impact scales as 1 / sqrt(k)
      o << "; passes at " << scaled("dem.stiffness", scene_.dem.k_n, overlap, kOverlapLimit, -0.5, " N/m")
        << " (now " << num(scene_.dem.k_n) << " N/m)";
    throw RunError(o.str());
  }
  if (overlap > kOverlapWarn && !warned_overlap_) {
    warned_overlap_ = true;
    log::warn("guard: the largest contact overlap reached ", overlap, " of a diameter (particle ",
              p.max_overlap_particle, ") at ", where(), " (warn above ", kOverlapWarn, ", stopped above ",
              kOverlapLimit, "; dem.stiffness)");
  }
  if (scene_.needs_fluid()) {
    // The porosity floor over the last kFloorWindow steps (fewer at the start): a mean, so
    // that one step's dense cell does not stop a bed that the floor leaves alone.
    FloorState& f = state.floor;
    f.shares.push_back(static_cast<double>(f.hits) / static_cast<double>(grid_.cells()));
    if (f.shares.size() > kFloorWindow) f.shares.erase(f.shares.begin());
    double sum = 0.0;
    for (double share : f.shares) sum += share;
    const double mean = sum / static_cast<double>(f.shares.size());
    if (mean > kFloorShareLimit) {
      const auto ijk = grid_.ijk(f.lowest_cell);
      std::ostringstream o;
      o << "the porosity floor acted on " << num(100.0 * mean) << "% of the gas cells (the mean share of the last "
        << f.shares.size() << " coupling steps), above the limit " << num(100.0 * kFloorShareLimit) << "%, at "
        << where() << ": the lowest porosity before the floor is " << num(f.lowest) << " in cell (" << ijk[0] << ", "
        << ijk[1] << ", " << ijk[2] << "), the floor coupling.porosity_floor = " << num(scene_.coupling.porosity_floor)
        << "; the gas flows there through a porosity the particles do not have: coupling.porosity_scheme: smoothed "
           "or divided (a grain spread over the cells it overlaps), larger cells (fewer fluid.cells), or a "
           "coupling.porosity_floor below the porosity the bed really has";
      throw RunError(o.str());
    }
  }
  const GasState& gas = state.gas;
  if (!gas.velocity.empty()) {
    const Vec3 h = grid_.spacing();
    for (std::size_t c = 0; c < gas.velocity.size(); ++c) {
      const Vec3& u = gas.velocity[c];
      const double pr = gas.pressure[c];
      if (!finite(u) || !std::isfinite(pr)) {
        const auto ijk = grid_.ijk(c);
        std::ostringstream o;
        o << "non-finite gas in cell (" << ijk[0] << ", " << ijk[1] << ", " << ijk[2] << ") at " << where()
          << ": velocity (" << u.x << ", " << u.y << ", " << u.z << ") m/s, pressure " << pr << " Pa";
        throw RunError(o.str());
      }
      const double cfl = interval * (std::abs(u.x) / h.x + std::abs(u.y) / h.y + std::abs(u.z) / h.z);
      if (cfl > w.gas_cfl) {
        w.gas_cfl = cfl;
        w.gas_cell = c;
      }
    }
    w.gas_ijk = grid_.ijk(w.gas_cell);
    if (w.gas_cfl > 1.0 && !warned_cfl_ && !scene_.coupling.adaptive) {
      warned_cfl_ = true;
      const auto ijk = w.gas_ijk;
      log::warn("guard: gas CFL ", w.gas_cfl, " in cell (", ijk[0], ", ", ijk[1], ", ", ijk[2], ") at ", where(),
                " (above 1 the gas step may grow; coupling.interval <= ", round_down(interval / w.gas_cfl * 0.5),
                " s or auto)");
    }
  }
  return w;
}

void IntervalControl::update(IntervalState& s, const Watched& w, Tick tick, Tick ticks_max, double dt) {
  const double worst = std::max(w.gas_cfl, w.travel);
  const Tick n = s.ticks(ticks_max);
  if (worst > kHigh && s.level < kIntervalLevels) {
    ++s.level;
    ++s.halvings;
    s.calm_steps = 0;
    log::info("coupling interval halved to ", static_cast<double>(n / 2) * dt, " s at t = ",
              static_cast<double>(tick) * dt, " s: ", w.gas_cfl >= w.travel ? "gas CFL " : "particle travel ", worst,
              " > ", kHigh, w.gas_cfl >= w.travel ? " in cell (" + std::to_string(w.gas_ijk[0]) + ", " +
                                                        std::to_string(w.gas_ijk[1]) + ", " + std::to_string(w.gas_ijk[2]) + ")"
                                                  : " (particle " + std::to_string(w.particle) + ")");
    return;
  }
  s.calm_steps = worst < kLow ? s.calm_steps + 1 : 0;
  if (s.level > s.start_level && s.calm_steps >= kCalmSteps && tick % (2 * n) == 0) {
    --s.level;
    ++s.restores;
    s.calm_steps = 0;
    log::info("coupling interval restored to ", static_cast<double>(2 * n) * dt, " s at t = ",
              static_cast<double>(tick) * dt, " s (gas CFL ", w.gas_cfl, ", particle travel ", w.travel, ")");
  }
}

}  // namespace cgc::coupler
