#pragma once
// A small valid scene for the coupler's in-process tests, read through the real scene
// reader, and the run state of its particles at rest.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "app/scene.hpp"
#include "app/state.hpp"

namespace cgc::coupler::testing {

/// Three 6 mm grains in a 4 x 8 x 4 cm box on 2 x 4 x 2 cells of 2 cm, gas model `mac`,
/// Di Felice drag, no gravity; `sets` are `key=value` overrides as `--set` takes them.
inline Scene small_scene(const std::vector<std::string>& sets = {}) {
  const std::string text = R"(
name: small
box: {lo: [0, 0, 0], hi: [0.04, 0.08, 0.04]}
fluid: {model: mac, cells: [2, 4, 2]}
dem: {gravity: [0, 0, 0]}
particles:
  list:
    - {diameter: 0.006, position: [0.01, 0.01, 0.01]}
    - {diameter: 0.006, fine_diameter: 0.003, position: [0.03, 0.02, 0.02]}
    - {diameter: 0.006, position: [0.02, 0.05, 0.03]}
coupling: {interval: 1.0e-3, drag_law: di_felice, porosity_scheme: divided}
run: {duration: 0.01}
measure: {probe_low: 0.01, probe_high: 0.05}
)";
  return read_scene(plumbing::SceneReader::with_overrides(YAML::Load(text), sets));
}

/// The run state at tick 0 for `scene`: its particles at rest as the DEM would report them.
inline CouplerState state_of(const Scene& scene) {
  CouplerState s;
  for (const ParticleSpec& p : scene.particles) {
    s.particles.position.push_back(p.position);
    s.particles.velocity.push_back(p.velocity);
    s.particles.radius.push_back(0.5 * p.diameter);
    s.fine_diameter.push_back(p.fine_diameter);
    s.density.push_back(p.density);
    s.volume.push_back(3.14159265358979323846 / 6.0 * p.diameter * p.diameter * p.diameter);
  }
  const std::size_t cells =
      static_cast<std::size_t>(scene.fluid.cells[0]) * scene.fluid.cells[1] * scene.fluid.cells[2];
  s.gas.velocity.assign(cells, Vec3{});
  s.gas.pressure.assign(cells, 0.0);
  s.gas.pressure_gradient.assign(cells, Vec3{});
  s.porosity.assign(cells, 1.0);
  return s;
}

}  // namespace cgc::coupler::testing
