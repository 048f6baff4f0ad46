#include "app/gas_hold.hpp"

#include <algorithm>
#include <cmath>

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

// The gas the particles feel: the cells of every layer of the grid up to one above the
// highest that holds 1 % solid or more (the smoothed porosity has tails) (their velocity and
// pressure gradient are interpolated to the particles). Above it the freeboard flow may develop for
// minutes (viscous diffusion across the box) without changing a force.
struct FeltCells {
  int nx = 1, ny = 1, top = -1;  // layers j <= top count
  bool operator()(std::size_t c) const {
    return static_cast<int>((c / static_cast<std::size_t>(nx)) % static_cast<std::size_t>(ny)) <=
           top;
  }
};

FeltCells felt_cells(const GasHoldRule& rule, const std::vector<double>& porosity) {
  FeltCells f{rule.nx, rule.ny, -1};
  for (std::size_t c = 0; c < porosity.size(); ++c)
    if (porosity[c] < 0.99)
      f.top = std::max(f.top, static_cast<int>((c / static_cast<std::size_t>(f.nx)) %
                                               static_cast<std::size_t>(f.ny)));
  f.top = std::min(f.top + 1, f.ny - 1);
  return f;
}

// max_c |a_c - b_c| / max_c |a_c| over the felt cells.
double relative_change(const std::vector<Vec3>& now, const std::vector<Vec3>& before,
                       const FeltCells& felt) {
  if (now.size() != before.size()) return 1.0;
  double diff = 0.0, scale = 0.0;
  for (std::size_t c = 0; c < now.size(); ++c) {
    if (!felt(c)) continue;
    diff = std::max(diff, norm(now[c] - before[c]));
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
  const FeltCells felt = felt_cells(rule, s.porosity);
  const double du = relative_change(s.gas.velocity, s.hold.velocity_before, felt);
  const double dg = relative_change(s.gas.pressure_gradient, s.hold.gradient_before, felt);
  s.hold.change = std::max(du, dg);
}

}  // namespace cgc::coupler
