#include "core/ticks.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace cgc {

Tick TimeBase::ticks(double s) const {
  const double n = s / dt;
  // 2^62: room for the sums of ticks a run makes (an end rounded up to a whole step).
  if (!(std::abs(n) < 0x1p62)) {
    std::ostringstream m;
    m << s << " s is " << n << " ticks of " << dt << " s, more than a 64-bit tick count holds";
    throw RunError(m.str());
  }
  return static_cast<Tick>(std::llround(n));
}

Tick whole_steps(double dt_couple, double dt_dem, const std::string& field) {
  if (!(dt_dem > 0.0) || !(dt_couple > 0.0))
    throw InputError(field, "time steps must be positive");
  const double ratio = dt_couple / dt_dem;
  const double n = std::round(ratio);
  if (n < 1.0 || std::abs(ratio - n) > 1e-9 * ratio) {
    std::ostringstream s;
    s.precision(10);
    s << "coupling interval " << dt_couple << " s is not a whole number of DEM steps of "
      << dt_dem << " s (ratio " << ratio << ")";
    throw InputError(field, s.str());
  }
  return static_cast<Tick>(n);
}

}  // namespace cgc
