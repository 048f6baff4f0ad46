#include "fluid/uniform.hpp"

namespace cgc::fluid {
namespace {

class Uniform final : public Model {
 public:
  explicit Uniform(const Setup& s) {
    const std::size_t n = s.grid.cells();
    fields_.velocity.assign(n, s.uniform_velocity);
    fields_.pressure.assign(n, 0.0);
    fields_.pressure_gradient.assign(n, Vec3{});
  }
  StepReport advance(double, double, const Exchange&) override { return {}; }
  const Fields& fields() const override { return fields_; }

 private:
  Fields fields_;
};

}  // namespace

std::unique_ptr<Model> make_uniform(const Setup& setup) { return std::make_unique<Uniform>(setup); }

}  // namespace cgc::fluid
