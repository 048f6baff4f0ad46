#pragma once
// What every DEM program of cgcosim reads off the wire the same way (dem_service and the
// LAMMPS engine, dem_service/lammps): DemSetup as dem_core's Params and particles, and the
// Forces held over the next advance (whole or partial). The one mapping between the wire
// and dem_core's plain structs, so that two engines cannot read a scene differently.
#include <cstdint>
#include <vector>

#include "cgcosim.pb.h"
#include "core/vec3.hpp"
#include "dem/solver.hpp"

namespace cgc::dem_service {

/// A DemSetup as dem_core sees it.
struct SetupRequest {
  dem::Params params;  ///< dt left at 0: the engine chooses it (dem::choose_time_step)
  std::vector<dem::Particle> particles;
  double coupling_interval = 0.0;   ///< [s]
  double time_step = 0.0;           ///< [s]; 0: time_step_fraction x t_c
  double time_step_fraction = 0.0;  ///< of the contact time
  Tick steps_multiple = 1;          ///< the steps per interval are a multiple of this (DemSetup.steps_multiple)
};

/// Reads `d`; RunError on a malformed message (wrong sizes, non-finite values, a box with
/// lo >= hi), InputError naming dem.options.KEY on any engine option (this code takes none).
SetupRequest read_setup(const cgcosim::wire::DemSetup& d);

/// The forces held over the next advance, by particle id: a partial Forces updates some.
struct HeldForces {
  std::vector<Vec3> force;         ///< [N]; empty before the first Forces
  std::vector<double> beta;        ///< linearised drag [kg/s]; empty: none
  std::vector<Vec3> gas_velocity;  ///< [m/s], with beta
  /// Takes `f` for `n` particles; RunError on a malformed one (docs/PROTOCOL.md).
  void take(const cgcosim::wire::Forces& f, std::size_t n);
};

}  // namespace cgc::dem_service
