#pragma once
// What the coupler's run loop and its coupling schemes see of the two services: plain
// structs of the data they exchange and two small interfaces. The links (links.hpp)
// implement them over the protocol; tests implement them in-process. Nothing here knows
// of sockets or Protobuf.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/ticks.hpp"
#include "core/vec3.hpp"

namespace cgc::coupler {

/// The particles at a tick as the DEM reports them, by particle id.
struct DemState {
  std::vector<Vec3> position;  ///< centres [m]
  std::vector<Vec3> velocity;  ///< [m/s]
  std::vector<Vec3>
      angular_velocity;            ///< [rad/s]; only as fresh as the last answer that carried it
  std::vector<double> radius;      ///< [m]; from the answer to Setup
  double kinetic_energy = 0.0;     ///< translational + rotational [J]
  double max_overlap_ratio = 0.0;  ///< largest overlap / diameter [-]
  std::uint32_t max_overlap_particle = 0;  ///< the particle of that contact (the lower id of a pair)
  double mean_contacts = 0.0;      ///< contacts per particle [-]
  double bed_height = 0.0;         ///< [m]
  double bulk_packing_fraction = 0.0;  ///< [-]
  Tick steps_done = 0;                 ///< DEM steps since Setup
  double compute_seconds = 0.0;        ///< the DEM's own compute time for this answer [s]
  /// The last answer was partial (State.partial): only the particles in `changed` (ids,
  /// ascending) moved or changed speed; `changed_from` holds their position and velocity
  /// before it. Empty `changed`: nothing moved.
  bool partial = false;
  std::vector<std::uint32_t> changed;
  std::vector<Vec3> changed_from_position, changed_from_velocity;
  /// Nothing moved since the previous answer.
  bool unchanged() const { return partial && changed.empty(); }
  /// Particles that left the domain through an open face (State.removed): by id, 1 when
  /// removed (empty while none has); `newly_removed` those of the last answer (ascending);
  /// the count and mass removed since Setup as the DEM reports them.
  std::vector<std::uint8_t> removed;
  std::vector<std::uint32_t> newly_removed;
  long long removed_total = 0;
  double removed_mass = 0.0;  ///< [kg]
  /// Sleeping particles (run.skip.sleep), as the DEM counts them since Setup.
  struct Sleep {
    long long asleep = 0;                ///< particles asleep now
    long long particle_steps_slept = 0;  ///< particle-steps not integrated
    long long sleeps = 0, wakes = 0;     ///< times a particle fell asleep, woke
    long long steps_all_asleep = 0;      ///< DEM steps in which nothing moved
  } sleep;
};

/// The gas at a tick as the fluid reports it, by cell (Grid::index order).
struct GasState {
  std::vector<Vec3> velocity;           ///< interstitial gas velocity [m/s]
  std::vector<double> pressure;         ///< modified pressure [Pa]
  std::vector<Vec3> pressure_gradient;  ///< [Pa/m]
  int iterations = 0;                   ///< pressure-solver iterations of the last step
  double residual = 0.0;                ///< its final relative residual
  double compute_seconds = 0.0;         ///< the fluid's own compute time for this answer [s]
  bool held = false;                    ///< the last answer was to a hold: the fields as they were
};

/// A service's checkpoint image, as it answered Checkpoint (opaque to the coupler).
struct ServiceImage {
  std::string format;  ///< the service's name for its layout (CheckpointState.format)
  std::string state;
};

/// The step the DEM chose for the scene's particles and contact law (its answer to Setup).
struct DemStep {
  double time_step = 0.0;         ///< one tick [s]
  Tick ticks_per_step = 1;        ///< DEM steps in one coupling interval
  double contact_time = 0.0;      ///< of the lightest pair [s]
  double stable_time_step = 0.0;  ///< the DEM's bound [s]
};

/// The fluid force on each particle for the next advance: either `force` alone, or the
/// linearised drag beta_i (u_i - v) the DEM re-evaluates each substep plus `force` (then
/// the pressure force only). Views of the coupler's arrays, valid during the call.
struct ForcesOut {
  std::span<const Vec3> force;         ///< [N]
  std::span<const double> beta;        ///< [kg/s], or empty
  std::span<const Vec3> gas_velocity;  ///< [m/s], or empty
  /// Partial: the arrays hold the particles `changed` (ids, ascending) alone; every other
  /// particle keeps the force it was last sent (Forces.partial).
  bool partial = false;
  std::span<const std::uint32_t> changed;
};

/// The solid phase per cell for the next fluid step (views, valid during the call).
struct ExchangeOut {
  std::span<const double> porosity;      ///< [-]
  std::span<const Vec3> solid_velocity;  ///< beta-weighted [m/s]
  std::span<const double> beta;          ///< [kg/(m^3 s)]
};

/// What the coupler spent on one service [s].
struct LinkCosts {
  double compute_seconds = 0.0;  ///< the service's own computing, as it reports
  double wait_seconds = 0.0;     ///< the coupler blocked waiting for its answers
};

/// Messages and bytes through the coupler's socket.
struct LinkTraffic {
  std::uint64_t messages_sent = 0, messages_received = 0;
  std::uint64_t bytes_sent = 0, bytes_received = 0;
  double encode_seconds = 0.0;  ///< serialising and handing to ZeroMQ [s]
};

/// The DEM service as a coupling scheme drives it.
class DemPeer {
 public:
  virtual ~DemPeer() = default;
  /// Sends the forces held over the next advance (stamped `tick`).
  virtual void send_forces(Tick tick, const ForcesOut& forces) = 0;
  /// Asks for an advance from `from` to `until`; `with_angular_velocity` asks the answer to
  /// carry the spins too.
  virtual void advance(Tick from, Tick until, bool with_angular_velocity) = 0;
  /// Waits for the answer stamped `tick` and decodes it into `into` (arrays reused).
  virtual void await_state(Tick tick, DemState& into) = 0;
};

/// The fluid service as a coupling scheme drives it.
class FluidPeer {
 public:
  virtual ~FluidPeer() = default;
  /// Sends the exchange held over the next fluid step (stamped `tick`).
  virtual void send_exchange(Tick tick, const ExchangeOut& exchange) = 0;
  /// Asks for a fluid step from `from` to `until`.
  virtual void advance(Tick from, Tick until) = 0;
  /// Asks the fluid to move from `from` to `until` without a step, its fields held
  /// (run.skip.steady_gas); the answer leaves the GasState as it was.
  virtual void hold(Tick from, Tick until) = 0;
  /// Waits for the answer stamped `tick` and decodes it into `into` (arrays reused).
  virtual void await_fields(Tick tick, GasState& into) = 0;
};

}  // namespace cgc::coupler
