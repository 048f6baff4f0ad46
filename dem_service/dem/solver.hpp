#pragma once
// dem_core: the discrete element solver of PAPER.md §2. It knows particles, contacts,
// walls, gravity and an external force per particle; nothing of gas or coarse graining.
//
// Contract with the service adapter (dem_service/service.cpp): every array in this
// public API is indexed by particle id, 0..N-1 in the order the particles were given.
// Any internal reordering (by cell, for locality) stays hidden behind it.
//
// Call protocol: construct (validates the parameters, throws InputError naming the
// field), then repeatedly set_external_forces / set_linearised_drag (optional; held
// until the next call) and advance(steps); read the state and diagnostics in between.
// Results are bit-identical whatever the OpenMP thread count.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/ticks.hpp"
#include "core/vec3.hpp"

namespace cgc::dem {

/// The contact law's parameters in physical terms (PAPER.md Table 1); damping and
/// contact time are derived from them by the law (contact.hpp, contact_time). The scene
/// key of each is in its comment.
struct ContactParams {
  double k_n = 1.0e4;        ///< normal spring stiffness [N/m], > 0 (dem.stiffness)
  double restitution = 0.5;  ///< normal restitution e, in (0, 1] (dem.restitution)
  double friction = 0.1;     ///< Coulomb friction coefficient mu [-], >= 0 (dem.friction)
  /// Tangential stiffness k_t / k_n [-], > 0 (dem.tangential_stiffness_ratio).
  double k_t_ratio = 2.0 / 7.0;
  /// Tangential damping C_t / C_n [-], >= 0 (dem.tangential_damping_ratio). The default
  /// 2/7 gives the tangential oscillator the damping ratio of the normal one when
  /// k_t = 2/7 k_n: a solid sphere's tangential effective mass is 2/7 m_eff
  /// (1/m_t = 1/m_eff + a_i^2/I_i + a_j^2/I_j with I = 2/5 m r^2), so k_t / m_t = k_n / m_eff
  /// and C_t / (2 sqrt(k_t m_t)) = zeta_n.
  double damping_t_ratio = 2.0 / 7.0;
};

/// Planar walls on the faces of an axis-aligned box; each acts on a particle with the
/// contact law of a pair of effective mass m (the wall being infinitely heavy), so the
/// wall restitution equals the pair restitution.
struct Walls {
  Vec3 lo, hi;  ///< box corners [m]
  bool enabled[6] = {true, true, true, true, true, true};  ///< x-, x+, y-, y+, z-, z+
  /// An open domain: a particle whose centre passes the plane of an absent face (enabled
  /// false) has left the box and is removed from the run (Solver::removed). false: the
  /// planes of absent faces mean nothing (particles in free space).
  bool remove_leaving = false;
};

/// A particle that left through an open face (Walls::remove_leaving): its state as it
/// left, at the end of the step in which its centre passed the plane.
struct Removal {
  std::uint32_t id = 0;   ///< particle id
  std::uint32_t face = 0; ///< the face it left by: 0..5 = x-, x+, y-, y+, z-, z+
  Tick step = 0;          ///< the DEM step it left in (Solver::steps_done after it)
  Vec3 position, velocity, angular_velocity;  ///< [m], [m/s], [rad/s]
  double radius = 0.0;    ///< [m]
  double mass = 0.0;      ///< [kg]
};

/// Sleeping particles (run.skip.sleep*; solver.cpp, "Sleeping"): a particle that has stayed
/// quiescent for `time` (speed and rim speed below `speed`, net force below `force` of its
/// weight) is held at rest: not integrated, its contacts with other sleeping particles and
/// walls held as they were (forces and tangential springs). Its contacts with awake
/// particles are still evaluated, and it wakes, with the sleeping particles it touches, when
/// the external force on it (set_external_forces, and the linearised drag's beta u at rest)
/// has moved by more than `wake_force` of its weight, or its contact force by more than
/// `wake_force` of its load (its weight, or the sum of its contact forces when it carries
/// more: a grain deep in a bed), from those it fell asleep under. Needs gravity (the weight
/// sets the force scale).
struct Sleep {
  bool enabled = false;      ///< run.skip.sleep
  /// Quiescent: speed |v| and rim speed |w| r below this [m/s] (run.skip.sleep_speed); for a
  /// particle that touches one wall and no other particle, the spin about the wall's normal
  /// is left out of |w| (the law does not damp it: a rattler could spin on the floor for
  /// ever) ...
  double speed = 1.0e-3;
  /// ... and the net force (contacts, walls, gravity, external) below this fraction of the
  /// particle's weight m |g| [-] (run.skip.sleep_force) ...
  double force = 0.02;
  /// ... at every look for this long [s] (run.skip.sleep_time): four looks in the contact
  /// time of the lightest pair, and at least 16 in the window.
  double time = 5.0e-3;
  /// A sleeping particle's external force may move this fraction of its weight, and its
  /// contact force this fraction of its load, before it wakes [-] (run.skip.wake_force).
  double wake_force = 0.01;
  /// While no particle sleeps, the quiescent ones fall asleep only once they are at least
  /// this fraction of all particles [-] (run.skip.sleep_batch; 0: any number). With some
  /// asleep, a step takes the passes for sleepers, which cost more per particle they visit
  /// than the one-pass loop of an awake bed: a few sleepers in a moving bed would slow it.
  double batch = 0.2;
};

/// What sleeping saved so far (Solver::sleep_stats).
struct SleepStats {
  std::size_t asleep = 0;                  ///< particles asleep now
  std::uint64_t particle_steps_slept = 0;  ///< particle-steps not integrated
  std::uint64_t sleeps = 0;                ///< times a particle fell asleep
  std::uint64_t wakes = 0;                 ///< times a particle woke
  std::uint64_t steps_all_asleep = 0;      ///< steps in which no particle moved
};

/// Everything the solver needs besides the particles.
struct Params {
  Vec3 gravity{0.0, -9.81, 0.0};  ///< [m/s^2]
  /// The contact law by name, one of contact_laws() (contact.hpp; dem.contact_law).
  std::string contact_law = "linear_spring_dashpot";
  ContactParams contact;  ///< the contact law's parameters, shared by pairs and walls
  Walls walls;            ///< the box (dem.walls)
  /// DEM time step [s], in (0, stable_time_step] (dem.time_step; see choose_time_step).
  double dt = 0.0;
  /// Verlet-list skin [m]: pairs closer than r_i + r_j + skin are listed; the list is
  /// rebuilt when a particle has moved skin / 2. 0 picks 0.1 x the largest diameter
  /// (dem.skin).
  double skin = 0.0;
  /// false freezes every particle's spin (infinite moment of inertia): spheres then
  /// slide like blocks. For tests against block answers and point-particle comparisons
  /// (dem.rotation).
  bool rotation = true;
  /// OpenMP threads; 0 uses the OpenMP default (omp_set_num_threads) (dem.threads).
  int threads = 0;
  Sleep sleep;  ///< sleeping particles; off by default
};

/// One particle as given at set-up (or read back from a saved bed).
struct Particle {
  Vec3 position;          ///< centre [m]
  Vec3 velocity;          ///< [m/s]
  Vec3 angular_velocity;  ///< [rad/s]
  double radius = 0.0;    ///< [m]
  double density = 0.0;   ///< [kg/m^3]
};

/// Bulk diagnostics of the current state. Sums are formed in a fixed order, so they are
/// bit-identical whatever the thread count.
struct Diagnostics {
  double kinetic_energy = 0.0;     ///< translational + rotational [J]
  /// Energy stored in the contact springs, pairs and walls: sum of k_n delta^2 / 2 +
  /// k_t |xi|^2 / 2 over contacts (xi the tangential spring) [J].
  double elastic_energy = 0.0;
  /// Largest overlap over contacts, divided by the mean diameter of the pair (r_i + r_j)
  /// or, at a wall, by the particle's diameter [-].
  double max_overlap_ratio = 0.0;
  /// The particle (by id) of that contact: the lower id of a pair, or the particle at the
  /// wall; the lowest such id where contacts tie. 0 without contacts.
  std::size_t max_overlap_particle = 0;
  double mean_contacts = 0.0;      ///< particle-particle contacts per particle (x2 / N)
  /// Top of the bed [m]: the mean over x-z columns (one largest diameter wide, inside the
  /// walls' x-z extent) of the highest particle top (y + r) whose centre lies in the
  /// column; empty columns skipped. See bed.hpp for why this definition.
  double bed_height = 0.0;
};

/// Contact duration t_c [s] of a contact of effective mass `m_eff` [kg] under the law
/// `params.contact_law` (InputError on dem.contact_law if unknown). For the linear
/// spring-dashpot: t_c = pi / (omega_0 sqrt(1 - zeta^2)), omega_0 = sqrt(k_n / m_eff).
double contact_time(const Params& params, double m_eff);

/// Largest time step [s] that the integrator is held to be stable at for these particles
/// under the law `params.contact_law` (its stable_time_step; contact.hpp). For the linear
/// spring-dashpot: 2 (sqrt(1 + 4 zeta^2) - 2 zeta) / omega_max, the exact bound of the
/// solver's scheme on a damped oscillator, with omega_max^2 = 2 Z k / m_min the Gershgorin
/// bound of a particle of the lightest mass touching Z = 12 others (dense monodisperse
/// packing), k = max(k_n, 7/2 k_t); about 0.118 t_c for e = 0.5
/// (linear_spring_dashpot.hpp). Throws InputError if `particles` is empty.
double stable_time_step(const Params& params, const std::vector<Particle>& particles);

/// The default DEM step [s]: `fraction` of the contact time of the stiffest, lightest pair
/// (the two lightest particles: m_eff = m_min / 2). The paper-style default is t_c / 20.
double default_time_step(const Params& params, const std::vector<Particle>& particles,
                         double fraction = 1.0 / 20.0);

/// The DEM step fitted to a coupling interval.
struct StepChoice {
  double dt = 0.0;              ///< the step [s]: interval / steps_per_interval
  Tick steps_per_interval = 1;  ///< whole DEM steps in one coupling interval
  double contact_time = 0.0;    ///< t_c of the lightest pair under the law [s]
  double stable_step = 0.0;     ///< the law's stable bound for these particles [s]
};

/// `time_step` > 0: that step, which must divide `coupling_interval` (InputError on
/// "coupling.interval" via cgc::whole_steps) and stay below the stable bound (InputError on
/// "dem.time_step"); 0: `fraction` x t_c, lowered so the interval holds a whole number of
/// steps (InputError on "dem.time_step_fraction" when fraction x t_c exceeds the bound).
/// params.dt is ignored. t_c is the contact time of the two lightest particles
/// (m_eff = m_min / 2), the bound stable_time_step(); the contact parameters and the law's
/// name are checked first (checked_law, contact.hpp), and `fraction` must be in (0, 1].
/// `steps_multiple` > 1: with `fraction`, the steps per interval are rounded up to a
/// multiple of it; with `time_step`, they must be one (InputError on "dem.time_step").
StepChoice choose_time_step(const Params& params, const std::vector<Particle>& particles,
                            double coupling_interval, double time_step, double fraction,
                            Tick steps_multiple = 1);

/// The DEM solver: velocity-Verlet integration of translation and rotation with the
/// contact law `params.contact_law` (contact.hpp), cell + Verlet-list neighbour search and
/// OpenMP loops.
class Solver {
 public:
  /// Validates `params` and `particles` (InputError naming the scene key, e.g.
  /// "dem.time_step" when dt exceeds stable_time_step, with the numbers; "particles[3].radius"
  /// for a particle's field) and computes the initial contact forces.
  Solver(const Params& params, std::vector<Particle> particles);
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Number of particles, ids 0..size()-1 (those removed included).
  std::size_t size() const { return n_; }
  /// Particles still in the box (size() less those removed).
  std::size_t present() const;
  /// The particles that left through an open face (Walls::remove_leaving), in the order
  /// they left (by id within a step). A removed particle takes no further part: it is
  /// not integrated, touches nothing and feels no force; the by-id accessors below give
  /// its state as it left (contact force zero), and the diagnostics leave it out.
  const std::vector<Removal>& removed() const;
  /// The parameters as given (dt and skin as used).
  const Params& params() const { return params_; }
  /// DEM steps advanced since construction.
  Tick steps_done() const { return steps_; }

  /// External force on each particle (by id) [N], held constant until the next call (a
  /// removed particle's is ignored).
  void set_external_forces(const std::vector<Vec3>& force);

  /// Linearised drag: from now on particle i also feels beta_i (u_i - v_i), re-evaluated
  /// at every substep with its current velocity v_i (integrated implicitly, so stable for
  /// any beta). `beta` [kg/s] and `gas_velocity` u [m/s] are by id; held until the next
  /// call; two empty vectors switch the drag off. The total force is then
  /// F_i = f_i + beta_i (u_i - v_i) with f_i from set_external_forces (DESIGN.md step 5).
  void set_linearised_drag(const std::vector<double>& beta, const std::vector<Vec3>& gas_velocity);

  /// Advances `steps` DEM steps of params().dt.
  void advance(Tick steps);

  /// Centres by id [m].
  std::vector<Vec3> positions() const;
  /// Velocities by id [m/s].
  std::vector<Vec3> velocities() const;
  /// Angular velocities by id [rad/s].
  std::vector<Vec3> angular_velocities() const;
  /// Radii by id [m].
  std::vector<double> radii() const;
  /// One of the by-id arrays above handed to `sink` in blocks of consecutive ids, in id
  /// order, without a copy of the whole array (the DEM service writes them straight into
  /// its messages). The blocks are valid only during the call to `sink`.
  enum class ById { kPosition, kVelocity, kAngularVelocity };
  void stream(ById what, const std::function<void(std::span<const Vec3>)>& sink) const;
  /// Masses by id [kg] (density x 4/3 pi r^3).
  std::vector<double> masses() const;
  /// Particle-particle contacts of each particle, by id (walls excluded).
  std::vector<int> contact_counts() const;
  /// Bulk diagnostics of the current state; `with_elastic_energy` = false leaves
  /// elastic_energy at 0 and saves a pass over the contacts.
  Diagnostics diagnostics(bool with_elastic_energy = true) const;
  /// Neighbour-list builds so far (the first one included); for benchmarks and tests.
  std::size_t neighbour_builds() const;

  /// Sleeping particles: counters (Params::sleep).
  SleepStats sleep_stats() const;
  /// Whether each particle (by id) is asleep.
  std::vector<bool> asleep() const;
  /// Changes whenever a particle may have moved or changed speed: equal values mean equal
  /// positions, velocities and contact forces (the state of a bed asleep throughout).
  std::uint64_t revision() const;
  /// Contact and wall force on each particle (by id) of the last step [N].
  std::vector<Vec3> contact_forces() const;
  /// The tangential spring of every touching pair, keyed by the ids (lower first; the spring
  /// of the lower id relative to the higher) [m], sorted by key.
  struct Spring {
    std::uint32_t i = 0, j = 0;
    Vec3 xi;
  };
  std::vector<Spring> springs() const;

  /// Checkpoints: an image of everything the next step depends on (particles in memory
  /// order, contact springs, neighbour list, held forces, sleep state, step count). A Solver
  /// built from the same Params and particles and given the image by restore() continues
  /// bit-identically, on any thread count. restore() throws RunError on an image of
  /// another layout, contact law or particle count, or a damaged one.
  std::string save() const;
  void restore(std::string_view image);

 private:
  struct Impl;
  Params params_;
  std::size_t n_ = 0;
  Tick steps_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cgc::dem
