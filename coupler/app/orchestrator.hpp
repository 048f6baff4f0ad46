#pragma once
// The coupler's run: handshake, setup, the coupling loop in integer ticks, output,
// and a clean stop when anything fails (docs/PROTOCOL.md gives the message order).
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/ticks.hpp"
#include "core/vec3.hpp"
#include "coupling/forces.hpp"
#include "coupling/mapping.hpp"
#include "plumbing/h5.hpp"
#include "plumbing/json.hpp"
#include "plumbing/transport.hpp"
#include "scene.hpp"

namespace cgc::coupler {

/// A service that failed, vanished, hung or broke the protocol. Exit code 1.
class ServiceFailure : public RunError {
 public:
  using RunError::RunError;
};

class Orchestrator {
 public:
  /// `out_dir` receives run.h5 and summary.json; `endpoint` is where services connect.
  Orchestrator(Scene scene, std::string out_dir, std::string endpoint);
  ~Orchestrator();

  /// Runs the scene to its end. Returns the exit code (0 done, 1 failed, 2 bad input
  /// discovered at handshake, e.g. a fluid model the fluid service does not offer).
  int run();

 private:
  struct Peer {
    std::string name;              ///< routing id: "dem" or "fluid"
    bool needed = false;
    bool connected = false;
    cgcosim::wire::Hello hello;
    double compute_seconds = 0.0;  ///< reported by the service
    double wait_seconds = 0.0;     ///< coupler time blocked waiting for its answers
  };

  void handshake();
  void send_setup();
  void coupling_step();
  /// Maps the particles, sends Exchange and Advance to the fluid.
  void send_exchange_and_advance(Tick next);
  /// Computes the fluid forces (fluid runs), sends Forces and Advance to the DEM.
  void send_forces_and_advance(Tick next);
  /// Advance from tick_ to `next` for `p`.
  void send_advance(Peer& p, Tick next);
  void record_series();
  void write_frame();
  void write_bed() const;
  /// Mean modified pressure over the horizontal plane at height `y` [Pa] (linear between
  /// the two layers of cell centres around it).
  double plane_pressure(double y) const;
  double rms_speed() const;
  /// Porosity of the slab between the two pressure probes, from the particles [-].
  double slab_porosity() const;
  void print_progress(bool final);
  void write_summary(const std::string& status, const std::string& error);
  void stop_services(const std::string& reason);
  Peer& peer(const std::string& name);
  std::string describe(const Peer& p) const;
  /// Sends to `p` or throws ServiceFailure.
  void send(Peer& p, plumbing::Envelope& e, std::span<const plumbing::ArrayField> arrays = {});
  /// Waits for `p`'s answer of kind `body` stamped `tick`, or throws ServiceFailure.
  plumbing::Envelope await(Peer& p, plumbing::Envelope::BodyCase body, Tick tick);
  void take_state(const cgcosim::wire::State& s, bool with_radii);
  void take_fields(const cgcosim::wire::Fields& f);

  Scene scene_;
  std::string out_dir_, endpoint_;
  TimeBase time_;
  Tick tick_ = 0, end_tick_ = 0, ticks_per_frame_ = 0;
  std::unique_ptr<plumbing::CouplerSocket> socket_;
  std::unique_ptr<plumbing::RunFile> out_;
  std::map<std::string, std::deque<plumbing::Envelope>> pending_;  ///< answers that came early
  Peer dem_ = named("dem"), fluid_ = named("fluid");
  static Peer named(const char* n) {
    Peer p;
    p.name = n;
    return p;
  }

  // Particle state (by id) and gas fields (by cell), as last received.
  std::vector<Vec3> position_, velocity_, force_;
  std::vector<double> radius_, volume_;
  std::vector<double> fine_diameter_;  ///< d_f by particle id (= 2 r when resolved)
  Grid grid_;
  std::unique_ptr<coupling::Mapper> mapper_;
  std::unique_ptr<coupling::ForceModel> force_model_;
  std::string porosity_scheme_;
  double worst_momentum_residual_ = 0.0, worst_volume_residual_ = 0.0, min_porosity_ = 1.0;
  coupling::ParticleSet particle_set() const;
  /// Maps the particles to the grid and builds the exchange from the current gas.
  void map_particles();
  std::vector<Vec3> gas_velocity_, pressure_gradient_;
  std::vector<double> pressure_, porosity_;
  cgcosim::wire::State last_state_;
  int fluid_iterations_ = 0, iterations_max_ = 0;
  long long iterations_sum_ = 0;
  double residual_max_ = 0.0;
  coupling::DragLaw drag_;
  coupling::GasProps gas_;

  // Timing.
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_, last_progress_;
  double mapping_seconds_ = 0.0;  ///< particles to cells: porosity and the exchange for the gas
  double forces_seconds_ = 0.0;   ///< cells to particles: interpolation and drag
  double output_seconds_ = 0.0;
  std::size_t coupling_steps_ = 0;
  double total_mass_ = 0.0, initial_bed_height_ = 0.0;
  bool settled_ = false;
  std::vector<double> dpdy_;  ///< bed pressure gradient per coupling step [Pa/m]
  std::vector<double> dpdy_time_, slab_porosity_;
  std::vector<double> rms_speed_;  ///< rms particle speed per coupling step [m/s]
};

}  // namespace cgc::coupler
