#include "fluid/plug_flow.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "core/error.hpp"

#include "fluid/checks.hpp"

namespace cgc::fluid {
namespace {

class PlugFlow final : public Model {
 public:
  explicit PlugFlow(const Setup& s)
      : setup_((check_setup(s), s)), ny_(s.grid.ny), h_(s.grid.spacing().y) {
    if (s.grid.nx < 1 || s.grid.ny < 1 || s.grid.nz < 1)
      throw InputError("fluid.grid", "at least one cell per direction is required");
    if (!(h_ > 0.0)) throw InputError("fluid.grid", "the box must have hi > lo along y");
    const std::size_t n = s.grid.cells();
    fields_.velocity.assign(n, Vec3{});
    fields_.pressure.assign(n, 0.0);
    fields_.pressure_gradient.assign(n, Vec3{});
    layers_.assign(3 * static_cast<std::size_t>(ny_), 0.0);
  }

  StepReport advance(double t, double dt, const Exchange& ex) override {
    check_step(setup_.grid, steps_, t, dt, ex);
    const Grid& g = setup_.grid;
    const auto ny = static_cast<std::size_t>(ny_);
    // Layer means, summed in the grid's order.
    std::vector<double> eps(ny, 0.0), beta(ny, 0.0), src(ny, 0.0);
    const double per_layer = static_cast<double>(g.nx) * g.nz;
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const std::size_t c = g.index(i, j, k);
          const auto jj = static_cast<std::size_t>(j);
          eps[jj] += ex.porosity[c];
          beta[jj] += ex.beta[c];
          src[jj] += ex.beta[c] * ex.solid_velocity[c].y;
        }
    for (std::size_t j = 0; j < ny; ++j) {
      eps[j] /= per_layer;
      beta[j] /= per_layer;
      src[j] /= per_layer;
    }
    if (eps_old_.empty()) eps_old_ = eps;

    // Superficial flux on the layer faces (continuity), then the face gradients.
    std::vector<double> flux(ny + 1), grad(ny + 1);
    flux[0] = setup_.inflow.at(t + dt);
    for (std::size_t j = 0; j < ny; ++j) flux[j + 1] = flux[j] - h_ * (eps[j] - eps_old_[j]) / dt;
    for (std::size_t m = 1; m <= ny; ++m) {
      const bool top = m == ny;
      const double ef = top ? eps[m - 1] : 0.5 * (eps[m - 1] + eps[m]);
      const double bf = top ? beta[m - 1] : 0.5 * (beta[m - 1] + beta[m]);
      const double sf = top ? src[m - 1] : 0.5 * (src[m - 1] + src[m]);
      grad[m] = -(bf * flux[m] / ef - sf) / ef;
    }
    grad[0] = ny > 1 ? grad[1] : grad[ny];
    // Pressure from the outlet down.
    std::vector<double> p(ny);
    p[ny - 1] = -grad[ny] * 0.5 * h_;
    for (std::size_t m = ny - 1; m >= 1; --m) p[m - 1] = p[m] - grad[m] * h_;

    for (std::size_t j = 0; j < ny; ++j) {
      layers_[3 * j] = 0.5 * (flux[j] + flux[j + 1]) / eps[j];
      layers_[3 * j + 1] = p[j];
      layers_[3 * j + 2] = 0.5 * (grad[j] + grad[j + 1]);
    }
    spread_layers();
    eps_old_ = eps;
    ++steps_;
    return {};
  }

  // State: steps, the previous layer porosities (none before the first step), the layer
  // fields (velocity, pressure, gradient).
  std::vector<double> checkpoint() const override {
    std::vector<double> s{static_cast<double>(steps_), eps_old_.empty() ? 0.0 : 1.0};
    s.insert(s.end(), layers_.begin(), layers_.end());
    if (!eps_old_.empty()) s.insert(s.end(), eps_old_.begin(), eps_old_.end());
    return s;
  }

  void restore(const std::vector<double>& s) override {
    const auto ny = static_cast<std::size_t>(ny_);
    const bool ok = s.size() >= 2 && s.size() == 2 + 3 * ny + (s[1] != 0.0 ? ny : 0);
    if (!ok)
      throw RunError("fluid: the checkpoint does not fit a `plug_flow` model of " +
                     std::to_string(ny) + " layers (" + std::to_string(s.size()) + " values)");
    steps_ = static_cast<long>(s[0]);
    std::copy(s.begin() + 2, s.begin() + 2 + static_cast<std::ptrdiff_t>(3 * ny), layers_.begin());
    eps_old_.assign(s.begin() + 2 + static_cast<std::ptrdiff_t>(3 * ny), s.end());
    spread_layers();
  }

  const Fields& fields() const override { return fields_; }

 private:
  // The layer fields on every cell of their layer.
  void spread_layers() {
    const Grid& g = setup_.grid;
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const std::size_t c = g.index(i, j, k);
          const auto jj = static_cast<std::size_t>(j);
          fields_.velocity[c] = Vec3{0.0, layers_[3 * jj], 0.0};
          fields_.pressure[c] = layers_[3 * jj + 1];
          fields_.pressure_gradient[c] = Vec3{0.0, layers_[3 * jj + 2], 0.0};
        }
  }

  Setup setup_;
  int ny_;
  double h_;                     ///< layer thickness [m]
  std::vector<double> eps_old_;  ///< layer porosities of the previous step
  std::vector<double> layers_;   ///< per layer: velocity [m/s], pressure [Pa], gradient [Pa/m]
  Fields fields_;
  long steps_ = 0;
};

}  // namespace

std::unique_ptr<Model> make_plug_flow(const Setup& setup) {
  return std::make_unique<PlugFlow>(setup);
}

}  // namespace cgc::fluid
