#pragma once
// Checks shared by the fluid models: the setup (bad input, InputError naming the scene
// field) and each step's exchange and step size (a broken coupling invariant, RunError).
#include <string>

#include "fluid/model.hpp"

namespace cgc::fluid {

/// Throws InputError unless the gas and solver settings of `s` are in range.
void check_setup(const Setup& s);

/// "fluid step N (t = a s to b s)" for messages; `step` counts completed steps.
std::string step_name(long step, double t, double dt);

/// Throws RunError unless `dt` and `t` are finite with dt > 0, and `ex` has one entry per
/// cell of `grid` with porosity in (0, 1], finite beta >= 0 and finite solid velocity.
void check_step(const Grid& grid, long step, double t, double dt, const Exchange& ex);

}  // namespace cgc::fluid
