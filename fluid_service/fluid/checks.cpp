#include "fluid/checks.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace cgc::fluid {

void check_setup(const Setup& s) {
  if (!(s.gas.density > 0.0) || !std::isfinite(s.gas.density))
    throw InputError("gas.density", "must be > 0 kg/m^3");
  if (!(s.gas.viscosity >= 0.0) || !std::isfinite(s.gas.viscosity))
    throw InputError("gas.viscosity", "must be >= 0 Pa s");
  if (!(s.pressure_tolerance > 0.0 && s.pressure_tolerance < 1.0))
    throw InputError("fluid.pressure_tolerance", "must be in (0, 1)");
  if (s.max_iterations < 1) throw InputError("fluid.max_iterations", "must be >= 1");
}

std::string step_name(long step, double t, double dt) {
  std::ostringstream o;
  o << "fluid step " << step + 1 << " (t = " << t << " s to " << t + dt << " s)";
  return o.str();
}

void check_step(const Grid& grid, long step, double t, double dt, const Exchange& ex) {
  if (!(dt > 0.0) || !std::isfinite(dt) || !std::isfinite(t))
    throw RunError(step_name(step, t, dt) + ": the step must be finite and > 0");
  const std::size_t n = grid.cells();
  if (ex.porosity.size() != n || ex.beta.size() != n || ex.solid_velocity.size() != n)
    throw RunError(step_name(step, t, dt) + ": exchange sizes (porosity " +
                   std::to_string(ex.porosity.size()) + ", beta " + std::to_string(ex.beta.size()) +
                   ", solid velocity " + std::to_string(ex.solid_velocity.size()) +
                   ") differ from the " + std::to_string(n) + " cells of the grid");
  for (std::size_t c = 0; c < n; ++c) {
    const double e = ex.porosity[c], b = ex.beta[c];
    const Vec3& v = ex.solid_velocity[c];
    if (!(e > 0.0 && e <= 1.0) || !(b >= 0.0) || !std::isfinite(b) || !std::isfinite(v.x) ||
        !std::isfinite(v.y) || !std::isfinite(v.z)) {
      std::ostringstream o;
      o << step_name(step, t, dt) << ": exchange of cell " << c << " out of range: porosity " << e
        << " (allowed (0, 1]), beta " << b << " kg/(m^3 s) (allowed >= 0, finite), solid velocity ("
        << v.x << ", " << v.y << ", " << v.z << ") m/s (finite)";
      throw RunError(o.str());
    }
  }
}

}  // namespace cgc::fluid
