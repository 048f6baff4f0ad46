#pragma once
// dem_lammps' engine: dem_core's model (dem::Params: the linear spring-dashpot law with
// tangential history, the box walls, gravity, an external force per particle) run by
// LAMMPS through its C library interface, spread over the MPI ranks of a communicator.
// Plain structs in and out: no sockets, no Protobuf (the service adapter, service.cpp,
// does the wire).
//
// The mapping to LAMMPS (the one bench/dem/peers/run checks against dem_core on settled
// beds): atom_style sphere in SI units; pair_style gran/hooke/history with
// Kn = k_n, Kt = k_t_ratio k_n, gamma_n = C_n / m_eff = 2 zeta sqrt(k_n / m_eff) for a pair
// (m_eff = m / 2), gamma_t = damping_t_ratio gamma_n, the friction mu and tangential damping
// on; fix wall/gran hooke/history on each enabled box face with gamma_n = 2 zeta sqrt(k_n / m)
// (a wall contact has m_eff = m); zeta = -ln e / sqrt(pi^2 + ln^2 e) from
// dem::LinearSpringDashpot::damping_ratio; fix gravity; fix external pf/callback for the
// coupler's force, read by particle id at every step; fix nve/sphere (fix nve with
// dem.rotation false: spins held, an infinite moment of inertia); the neighbour skin of
// dem_core (0.1 x the largest diameter unless given), rebuilt when a particle has moved
// half of it. gran/hooke/history has one gamma_n for all pairs, so every particle must
// have the same mass (InputError on "particles" otherwise).
//
// What LAMMPS does differently from dem_core (bench/dem/peers/README.md): its dashpots see
// the half-step velocity (a first-order bias of the restitution in dt), its lever arm is r
// rather than r - delta/2, and its sums over ranks are in another order, so results are
// not bit-identical across rank counts (nor to dem_core).
//
// Collective calls. LAMMPS' library calls are collective over the communicator, so rank 0
// (the leader, which talks to the coupler) drives the others: each public call on the
// leader first tells the other ranks, which wait in follow(), to make the same call; they
// then run it together. The other ranks wait with a nonblocking broadcast polled with short
// sleeps, so they take no CPU while the coupler or the gas computes.
#include <mpi.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/ticks.hpp"
#include "core/vec3.hpp"
#include "dem/solver.hpp"

namespace cgc::dem_lammps {

class Engine {
 public:
  /// Opens LAMMPS on every rank of `comm` (collective; all ranks construct one).
  explicit Engine(MPI_Comm comm);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  int rank() const { return rank_; }
  int ranks() const { return ranks_; }
  bool leader() const { return rank_ == 0; }
  /// LAMMPS' version date, e.g. 20210929.
  int lammps_version() const { return version_; }

  /// Checks `params` (dt > 0 chosen; dem::checked_law) and `particles` for this engine:
  /// InputError naming the scene key of what it cannot run (dem.contact_law other than
  /// linear_spring_dashpot, particles of different masses, run.skip.sleep, a box not wider
  /// than a diameter). Any rank; no communication.
  static void check(const dem::Params& params, const std::vector<dem::Particle>& particles);

  // The leader's calls: each is collective (the other ranks make it in follow()).

  /// Builds the LAMMPS model of `params` (dt as chosen) with these particles (ids 0..N-1
  /// become LAMMPS atom ids 1..N); replaces any earlier one. check() first.
  void setup(const dem::Params& params, const std::vector<dem::Particle>& particles);
  /// The external force on each particle by id [N], held until the next call.
  void set_external_forces(const std::vector<Vec3>& force);
  /// Advances `steps` steps of params.dt.
  void advance(Tick steps);
  /// Gathers every particle's position, velocity and spin, by id, into the leader's copy.
  void gather();
  /// Releases the other ranks from follow().
  void stop();

  /// The other ranks: makes the leader's calls until stop().
  void follow();

  // The leader's copy of the state, by particle id, as of the last gather().
  const std::vector<Vec3>& positions() const { return x_; }
  const std::vector<Vec3>& velocities() const { return v_; }
  const std::vector<Vec3>& angular_velocities() const { return w_; }
  const std::vector<double>& radii() const { return r_; }
  const dem::Params& params() const { return params_; }
  std::size_t size() const { return r_.size(); }
  /// Steps advanced since setup().
  Tick steps_done() const { return steps_; }
  /// Bulk diagnostics of the last gather(), computed on the leader from the gathered
  /// state with dem_core's definitions (contacts and overlaps from centre distances, the
  /// surface height of bed.hpp), so that they do not depend on the rank count's
  /// decomposition. elastic_energy is left at 0.
  dem::Diagnostics diagnostics() const;

 private:
  enum Op : int { kStop = 0, kSetup = 1, kForces = 2, kAdvance = 3, kGather = 4 };
  /// Leader: tells the other ranks `op` and its payload; the others: waits for both.
  void announce(Op op, std::string& payload);
  Op await(std::string& payload);
  void run(Op op, const std::string& payload);  // every rank
  void do_setup(const std::string& payload);
  void do_gather();
  void command(const std::string& text);
  static void external_force(void* self, std::int64_t step, int nlocal, int* ids, double** x, double** f);

  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1, version_ = 0;
  void* lmp_ = nullptr;
  bool built_ = false;
  dem::Params params_;
  std::vector<double> r_, m_;
  std::vector<Vec3> x_, v_, w_;
  std::vector<double> force_;  ///< 3N, by id: what fix external adds at every step [N]
  Tick steps_ = 0;
};

}  // namespace cgc::dem_lammps
