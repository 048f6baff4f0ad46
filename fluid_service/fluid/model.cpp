#include "fluid/model.hpp"

#include <string>

#include "core/error.hpp"
#include "fluid/mac.hpp"
#include "fluid/plug_flow.hpp"
#include "fluid/uniform.hpp"

namespace cgc::fluid {

double InflowSchedule::at(double t) const {
  if (points.empty()) return 0.0;
  if (t <= points.front().first) return points.front().second;
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (t <= points[i].first) {
      const auto& [t0, v0] = points[i - 1];
      const auto& [t1, v1] = points[i];
      return t1 > t0 ? v0 + (v1 - v0) * (t - t0) / (t1 - t0) : v1;
    }
  }
  return points.back().second;
}

void Model::restore(const std::vector<double>& state) {
  if (!state.empty())
    throw RunError("fluid: this model keeps no state, but the checkpoint holds " +
                   std::to_string(state.size()) + " values");
}

const Registry<ModelFactory>& models() {
  static const Registry<ModelFactory> registry = [] {
    Registry<ModelFactory> r;
    r.add("uniform", [] { return ModelFactory{&make_uniform}; },
          "uniform gas velocity, zero pressure gradient (dilute tests)");
    r.add("mac", [] { return ModelFactory{&make_mac}; },
          "volume-averaged gas flow (model A) on a staggered grid, implicit exchange");
    r.add("plug_flow", [] { return ModelFactory{&make_plug_flow}; },
          "one-dimensional drag balance along y, layer by layer (fixed beds, sweeps)");
    return r;
  }();
  return registry;
}

std::unique_ptr<Model> make_model(const std::string& name, const Setup& setup,
                                  const std::string& field) {
  return models().make(name, field)(setup);
}

}  // namespace cgc::fluid
