#include "app/gas_hold.hpp"

#include <algorithm>
#include <cmath>

#include "coupling/interpolation.hpp"

namespace cgc::coupler {
namespace {

// The inflow of a piecewise-linear schedule at `t` [s] (constant beyond its ends).
double inflow_at(const std::vector<std::pair<double, double>>& s, double t) {
  if (t <= s.front().first) return s.front().second;
  for (std::size_t k = 1; k < s.size(); ++k)
    if (t <= s[k].first) {
      const auto [t0, v0] = s[k - 1];
      const auto [t1, v1] = s[k];
      return v0 + (v1 - v0) * (t - t0) / (t1 - t0);
    }
  return s.back().second;
}

bool inflow_constant(const GasHoldRule& rule, double t0, double t1) {
  const auto& s = rule.inflow_schedule;
  if (s.empty()) return true;
  const double v = inflow_at(s, t0);
  if (inflow_at(s, t1) != v) return false;
  for (const auto& [t, u] : s)
    if (t > t0 && t < t1 && u != v) return false;
  return true;
}

// max_i |u_i - b_i| / max_i |u_i| over the particles present, where u_i and b_i are the
// fields `now` and `before` interpolated at particle i's centre (as the force model does);
// over every cell when no particle is present (no force to keep: the gas itself).
double felt_change(const coupling::Interpolator& interp, const DemState& particles,
                   const std::vector<Vec3>& now, const std::vector<Vec3>& before) {
  if (now.size() != before.size()) return 1.0;
  std::vector<Vec3> delta(now.size());
  for (std::size_t c = 0; c < now.size(); ++c) delta[c] = now[c] - before[c];
  double diff = 0.0, scale = 0.0;
  bool any = false;
  for (std::size_t i = 0; i < particles.position.size(); ++i) {
    if (!particles.removed.empty() && particles.removed[i]) continue;
    const coupling::Stencil st = interp.stencil(particles.position[i]);
    diff = std::max(diff, norm(coupling::Interpolator::at(st, delta.data())));
    scale = std::max(scale, norm(coupling::Interpolator::at(st, now.data())));
    any = true;
  }
  if (!any)
    for (std::size_t c = 0; c < now.size(); ++c) {
      diff = std::max(diff, norm(delta[c]));
      scale = std::max(scale, norm(now[c]));
    }
  return scale > 0.0 ? diff / scale : (diff > 0.0 ? 1.0 : 0.0);
}

}  // namespace

bool may_hold(const GasHoldRule& rule, const CouplerState& s, Tick next) {
  if (!rule.enabled || !s.particles.partial || !(s.hold.change < rule.tolerance)) return false;
  if (s.hold.held_since >= 0 && next - s.hold.held_since > rule.max_hold) return false;
  if (!inflow_constant(rule, static_cast<double>(s.hold.solved_at) * rule.tick_seconds,
                       static_cast<double>(next) * rule.tick_seconds))
    return false;
  const std::vector<double>& was = s.hold.porosity_solved;
  if (was.size() != s.porosity.size()) return false;
  for (std::size_t c = 0; c < was.size(); ++c)
    if (!(std::fabs(s.porosity[c] - was[c]) < rule.tolerance)) return false;
  return true;
}

void note_held(CouplerState& s) {
  if (s.hold.held_since < 0) s.hold.held_since = s.tick;
  ++s.skipped.fluid_steps_held;
}

void note_solving(const GasHoldRule& rule, CouplerState& s) {
  s.hold.held_since = -1;
  if (!rule.enabled) return;
  s.hold.velocity_before = s.gas.velocity;
  s.hold.gradient_before = s.gas.pressure_gradient;
  s.hold.porosity_solved = s.porosity;
  s.hold.solved_at = s.tick;
}

void note_solved(const GasHoldRule& rule, CouplerState& s) {
  if (!rule.enabled) return;
  const coupling::Interpolator interp(rule.grid);
  const double du = felt_change(interp, s.particles, s.gas.velocity, s.hold.velocity_before);
  const double dg = felt_change(interp, s.particles, s.gas.pressure_gradient, s.hold.gradient_before);
  s.hold.change = std::max(du, dg);
}

}  // namespace cgc::coupler
