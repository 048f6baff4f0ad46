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

/// The gas's constant properties.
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

/// Condition on a pair of side walls (x = lo and hi, or z = lo and hi).
enum class Wall {
  no_slip,    ///< the gas velocity vanishes on the wall
  free_slip,  ///< no normal velocity and no shear stress (a symmetry plane)
};

/// Preconditioner of the conjugate-gradient pressure solve (`mac` model).
enum class Preconditioner {
  jacobi,     ///< diagonal scaling (Eigen::DiagonalPreconditioner)
  multigrid,  ///< one symmetric aggregation-multigrid V-cycle (fluid/multigrid.hpp)
};

/// Everything a fluid model needs at construction (the fluid part of the scene).
struct Setup {
  Grid grid;                   ///< the box and its cells (y up)
  Gas gas;                     ///< density and viscosity
  InflowSchedule inflow;       ///< superficial inflow along +y through the base
  Vec3 uniform_velocity;       ///< gas velocity of the `uniform` model [m/s]
  double pressure_tolerance = 1e-8;  ///< relative residual |b - A p|_2 / |b|_2 of the pressure solve
  int max_iterations = 1000;   ///< of the pressure solve
  /// Momentum convection rho eps (u.grad) u on (`mac`); off gives porous Stokes flow.
  bool convection = true;
  /// The exchange beta (u_s - u) at the new time level (`mac`). False treats it explicitly,
  /// for comparison only: stable only while beta dt / (rho_g eps) < 2 (DESIGN.md).
  bool implicit_exchange = true;
  Wall wall_x = Wall::no_slip;  ///< walls at x = lo and x = hi (`mac`)
  Wall wall_z = Wall::no_slip;  ///< walls at z = lo and z = hi (`mac`)
  /// Preconditioner of the pressure solve (`mac`).
  Preconditioner preconditioner = Preconditioner::multigrid;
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

/// What one fluid step reports about its pressure solve.
struct StepReport {
  int iterations = 0;     ///< pressure-solver iterations
  double residual = 0.0;  ///< final relative residual
};

/// A gas model: advanced one fluid step at a time on the coupler's exchange.
class Model {
 public:
  virtual ~Model() = default;
  /// Advances the gas from `t` to `t + dt` with the exchange held over the step.
  virtual StepReport advance(double t, double dt, const Exchange& exchange) = 0;
  /// The fields after the last advance().
  virtual const Fields& fields() const = 0;
  /// The model's state after the last step as a flat array, for checkpoints: a model built
  /// from the same Setup and given it by restore() continues bit-identically. Empty for a
  /// model without state.
  virtual std::vector<double> checkpoint() const { return {}; }
  /// Restores a checkpoint() (fields() included); throws RunError when `state` does not
  /// fit this model and grid.
  virtual void restore(const std::vector<double>& state);
};

using ModelFactory = std::unique_ptr<Model> (*)(const Setup&);

/// The fluid models by scene name (`mac`, `plug_flow`, `uniform`).
const Registry<ModelFactory>& models();

/// Builds the model called `name` (`field` is the scene path that chose it).
std::unique_ptr<Model> make_model(const std::string& name, const Setup& setup,
                                  const std::string& field = "fluid.model");

}  // namespace cgc::fluid
