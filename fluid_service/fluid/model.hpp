#pragma once
// fluid_core: gas flow on a structured grid through a porous bed (PAPER.md §3). It knows
// a grid, a porosity field, a momentum-exchange coefficient and boundary conditions;
// nothing of particles. Models come from a registry chosen by the scene (`fluid.model`).
//
// Conventions: the grid of core/grid.hpp; y is up. Velocities
// are interstitial gas velocities at cell centres. Pressure is the modified pressure,
// p - rho_g g.x (hydrostatic part removed), relative to the outlet; whoever applies the
// pressure force to particles adds the hydrostatic buoyancy separately.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/grid.hpp"
#include "core/registry.hpp"
#include "core/vec3.hpp"

namespace cgc::fluid {

using cgc::Grid;

struct Gas {
  double density = 1.2;       ///< [kg/m^3]
  double viscosity = 1.8e-5;  ///< dynamic viscosity [Pa s]
};

/// Superficial inflow velocity over the base as a piecewise-linear schedule in time.
struct InflowSchedule {
  std::vector<std::pair<double, double>> points;  ///< (time [s], superficial velocity [m/s])
  /// Velocity at `t` (held constant before the first and after the last point).
  double at(double t) const;
};

struct Setup {
  Grid grid;
  Gas gas;
  InflowSchedule inflow;       ///< superficial inflow along +y through the base
  Vec3 uniform_velocity;       ///< gas velocity of the `uniform` model [m/s]
  double pressure_tolerance = 1e-8;  ///< relative residual of the pressure solve
  int max_iterations = 1000;   ///< of the pressure solve
};

/// What the coupler hands the gas each fluid step, per cell.
struct Exchange {
  std::vector<double> porosity;      ///< eps in (0, 1]
  std::vector<Vec3> solid_velocity;  ///< mean particle velocity [m/s]
  std::vector<double> beta;          ///< momentum-exchange coefficient [kg/(m^3 s)]
};

/// What the gas returns, per cell (cell centres).
struct Fields {
  std::vector<Vec3> velocity;            ///< interstitial gas velocity [m/s]
  std::vector<double> pressure;          ///< modified pressure [Pa]
  std::vector<Vec3> pressure_gradient;   ///< of the modified pressure [Pa/m]
};

struct StepReport {
  int iterations = 0;     ///< pressure-solver iterations
  double residual = 0.0;  ///< final relative residual
};

class Model {
 public:
  virtual ~Model() = default;
  /// Advances the gas from `t` to `t + dt` with the exchange held over the step.
  virtual StepReport advance(double t, double dt, const Exchange& exchange) = 0;
  virtual const Fields& fields() const = 0;
};

using ModelFactory = std::unique_ptr<Model> (*)(const Setup&);

/// The fluid models by scene name (`uniform`, ...).
const Registry<ModelFactory>& models();

/// Builds the model called `name` (`field` is the scene path that chose it).
std::unique_ptr<Model> make_model(const std::string& name, const Setup& setup,
                                  const std::string& field = "fluid.model");

}  // namespace cgc::fluid
