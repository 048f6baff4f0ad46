#include "fluid/mac.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/error.hpp"
#include "fluid/checks.hpp"
#include "fluid/parallel.hpp"

namespace cgc::fluid {
namespace {

using Index3 = std::array<int, 3>;

}  // namespace

Mac::Mac(const Setup& setup)
    : setup_((check_setup(setup), setup)),
      mg_(setup.grid),
      options_{setup.gas.density,       setup.gas.viscosity, setup.convection,
               setup.implicit_exchange, setup.wall_x,        setup.wall_z},
      projection_(mg_, setup.preconditioner, setup.pressure_tolerance, setup.max_iterations),
      u_(make_face_arrays(mg_)),
      uhat_(make_face_arrays(mg_)),
      a_(make_face_arrays(mg_, 1.0)),
      fx_{make_face_arrays(mg_, 1.0), make_face_arrays(mg_), make_face_arrays(mg_)},
      eps_old_(mg_.grid.cells(), 1.0) {
  p_.setZero(static_cast<Eigen::Index>(mg_.grid.cells()));
  fields_.velocity.assign(mg_.grid.cells(), Vec3{});
  fields_.pressure.assign(mg_.grid.cells(), 0.0);
  fields_.pressure_gradient.assign(mg_.grid.cells(), Vec3{});
}

StepReport Mac::advance(double t, double dt, const Exchange& ex) {
  check_step(mg_.grid, steps_, t, dt, ex);
  if (!have_old_) eps_old_ = ex.porosity;  // no porosity change on the first step

  exchange_to_faces(mg_, ex, fx_);
  WorstFace worst;
  growth_ = predict(mg_, options_, dt, u_, fx_, uhat_, a_, &worst);
  if (!(growth_ <= 1.0 + 1e-9)) {
    // The factor is about 2 W - 1 for W the weights of the explicit update (proportional
    // to dt): W < 1, i.e. a step below dt 2 / (g + 1), passes.
    const double pass = dt * 2.0 / (growth_ + 1.0);
    std::ostringstream o;
    o << step_name(steps_, t, dt) << ": the explicit terms would grow by a factor " << growth_
      << " > 1 per step (convective CFL, viscous number"
      << (options_.implicit_exchange ? "" : " and the explicit exchange beta dt / (rho eps)")
      << " too large) at the " << "xyz"[worst.axis] << "-face (" << worst.face[0] << ", " << worst.face[1] << ", "
      << worst.face[2] << "), gas velocity " << u_[static_cast<std::size_t>(worst.axis)][mg_.faces[static_cast<std::size_t>(worst.axis)].index(worst.face)]
      << " m/s; reduce the fluid step: coupling.interval below " << std::setprecision(3) << pass
      << " s, or coupling.interval: auto";
    throw RunError(o.str());
  }

  // Inflow: superficial v0 at the new time level, so eps_f u = v0 on the base.
  const double v0 = setup_.inflow.at(t + dt);
  const FaceFamily& fy = mg_.faces[1];
  for (int k = 0; k < mg_.n[2]; ++k)
    for (int i = 0; i < mg_.n[0]; ++i) {
      const std::size_t f = fy.index(i, 0, k);
      uhat_[1][f] = v0 / fx_.porosity[1][f];
    }

  const PressureSolve ps =
      projection_.project(uhat_, a_, fx_.porosity, ex.porosity, eps_old_, dt, p_, u_);
  if (!ps.converged) {
    std::ostringstream o;
    o << step_name(steps_, t, dt) << ": the pressure solve did not converge: relative residual "
      << ps.residual << " after " << ps.iterations << " iterations (tolerance "
      << setup_.pressure_tolerance << ", at most " << setup_.max_iterations << " iterations)";
    throw RunError(o.str());
  }
  eps_old_ = ex.porosity;
  have_old_ = true;
  ++steps_;
  update_fields();
  return StepReport{ps.iterations, ps.residual};
}

void Mac::update_fields() {
  const int nx = mg_.n[0], ny = mg_.n[1], nz = mg_.n[2];
  const FaceArrays& eps_f = fx_.porosity;
#pragma omp parallel for collapse(2) schedule(static) if (worth_threads(mg_.grid.cells()))
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Index3 c{i, j, k};
        const std::size_t ic = mg_.cell(c);
        const double pc = p_[static_cast<Eigen::Index>(ic)];
        Vec3 vel, grad;
        for (std::size_t a = 0; a < 3; ++a) {
          const FaceFamily& fam = mg_.faces[a];
          Index3 hi = c;
          hi[a] += 1;
          const std::size_t f_lo = fam.index(c), f_hi = fam.index(hi);
          // Interstitial velocity from the mean superficial flux of the two faces.
          vel[static_cast<int>(a)] =
              0.5 * (eps_f[a][f_lo] * u_[a][f_lo] + eps_f[a][f_hi] * u_[a][f_hi]) / eps_old_[ic];
          // Mean of the two face gradients; walls carry none (Neumann), the inlet face
          // repeats the next face's gradient (linear pressure at the base), the outlet
          // face has P = 0 half a cell above the centre.
          const double h = mg_.h[a];
          const int na = mg_.n[a];
          auto face_grad = [&](int m) -> double {  // face m along a (0..na)
            Index3 lo = c, up = c;
            lo[a] = m - 1;
            up[a] = m;
            if (m > 0 && m < na)
              return (p_[static_cast<Eigen::Index>(mg_.cell(up))] -
                      p_[static_cast<Eigen::Index>(mg_.cell(lo))]) /
                     h;
            if (a != 1) return 0.0;
            if (m == na) return -p_[static_cast<Eigen::Index>(mg_.cell(lo))] / (0.5 * h);
            return 0.0;  // inlet: replaced below
          };
          double g_lo = face_grad(c[a]), g_hi = face_grad(c[a] + 1);
          if (a == 1 && c[a] == 0) g_lo = g_hi;
          grad[static_cast<int>(a)] = 0.5 * (g_lo + g_hi);
        }
        fields_.velocity[ic] = vel;
        fields_.pressure[ic] = pc;
        fields_.pressure_gradient[ic] = grad;
      }
}

std::vector<double> Mac::checkpoint() const {
  std::vector<double> s{static_cast<double>(steps_), have_old_ ? 1.0 : 0.0};
  for (const auto& f : u_) s.insert(s.end(), f.begin(), f.end());
  s.insert(s.end(), p_.data(), p_.data() + p_.size());
  s.insert(s.end(), eps_old_.begin(), eps_old_.end());
  return s;
}

void Mac::restore(const std::vector<double>& s) {
  std::size_t size = 2 + 2 * mg_.grid.cells();
  for (const auto& f : u_) size += f.size();
  if (s.size() != size)
    throw RunError("fluid: a `mac` checkpoint for this grid holds " + std::to_string(size) +
                   " values, this one " + std::to_string(s.size()));
  auto at = s.begin();
  steps_ = static_cast<long>(*at++);
  have_old_ = *at++ != 0.0;
  for (auto& f : u_) {
    std::copy(at, at + static_cast<std::ptrdiff_t>(f.size()), f.begin());
    at += static_cast<std::ptrdiff_t>(f.size());
  }
  const auto cells = static_cast<std::ptrdiff_t>(mg_.grid.cells());
  std::copy(at, at + cells, p_.data());
  at += cells;
  std::copy(at, at + cells, eps_old_.begin());
  // Face porosity of the last exchange, for the cell-centre velocity.
  Exchange last{eps_old_, std::vector<Vec3>(mg_.grid.cells()),
                std::vector<double>(mg_.grid.cells(), 0.0)};
  exchange_to_faces(mg_, last, fx_);
  update_fields();
}

std::unique_ptr<Model> make_mac(const Setup& setup) {
  return std::make_unique<Mac>(setup);
}

}  // namespace cgc::fluid
