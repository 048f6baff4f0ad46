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

// The change of the gas the particles feel: max_i |a_i - b_i| / max_i |a_i| for the gas
// velocity and for the pressure gradient, where a_i and b_i are the field now and before
// the step interpolated at particle i's centre (as the force model does); the larger of
// the two. Over every cell when no particle is present (no force to keep: the gas itself).
double felt_change(const coupling::Interpolator& interp, const DemState& particles, const GasState& gas,
                   const GasHoldState& hold) {
  const std::vector<Vec3>& u = gas.velocity;
  const std::vector<Vec3>& g = gas.pressure_gradient;
  if (hold.velocity_before.size() != u.size() || hold.gradient_before.size() != g.size()) return 1.0;
  std::vector<Vec3> du(u.size()), dg(g.size());
  for (std::size_t c = 0; c < u.size(); ++c) du[c] = u[c] - hold.velocity_before[c];
  for (std::size_t c = 0; c < g.size(); ++c) dg[c] = g[c] - hold.gradient_before[c];
  double u_diff = 0.0, u_scale = 0.0, g_diff = 0.0, g_scale = 0.0;
  bool any = false;
  for (std::size_t i = 0; i < particles.position.size(); ++i) {
    if (!particles.removed.empty() && particles.removed[i]) continue;
    const coupling::Stencil st = interp.stencil(particles.position[i]);
    u_diff = std::max(u_diff, norm(coupling::Interpolator::at(st, du.data())));
    u_scale = std::max(u_scale, norm(coupling::Interpolator::at(st, u.data())));
    g_diff = std::max(g_diff, norm(coupling::Interpolator::at(st, dg.data())));
    g_scale = std::max(g_scale, norm(coupling::Interpolator::at(st, g.data())));
    any = true;
  }
  if (!any)
    for (std::size_t c = 0; c < u.size(); ++c) {
      u_diff = std::max(u_diff, norm(du[c]));
      u_scale = std::max(u_scale, norm(u[c]));
      g_diff = std::max(g_diff, norm(dg[c]));
      g_scale = std::max(g_scale, norm(g[c]));
    }
  auto relative = [](double diff, double scale) { return scale > 0.0 ? diff / scale : (diff > 0.0 ? 1.0 : 0.0); };
  return std::max(relative(u_diff, u_scale), relative(g_diff, g_scale));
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
  // After a whole answer (the bed moving) the change is not looked at: the gas of a moving
  // bed does not hold, and the pass over every particle was 10% of the coupler's
  // instructions in a fluidised bed's step (callgrind, the 6 mm bed at 1.6 m/s). The first
  // partial answer then waits one solved step for a change to hold on.
  s.hold.change = s.particles.partial
                      ? felt_change(coupling::Interpolator(rule.grid), s.particles, s.gas, s.hold)
                      : 1.0;
}

}  // namespace cgc::coupler
