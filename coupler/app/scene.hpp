#pragma once
// The scene: everything a run needs, read from YAML by the coupler (the only process that
// reads it) and validated strictly. Every key is declared once in scene.cpp with type,
// default, unit, range and doc; docs/SCENES.md is generated from those declarations
// (`coupler --describe`).
#include <array>
#include <map>
#include <string>
#include <vector>

#include "core/grid.hpp"
#include "core/ticks.hpp"
#include "core/vec3.hpp"
#include "coupling/statistics.hpp"
#include "plumbing/scene_reader.hpp"

namespace cgc::coupler {

/// One explicitly placed particle.
struct ParticleSpec {
  double diameter = 0.0;       ///< simulated diameter d_c [m]
  double fine_diameter = 0.0;  ///< represented diameter d_f [m] (= diameter when resolved)
  double density = 0.0;        ///< [kg/m^3]
  Vec3 position, velocity;     ///< [m], [m/s]
  Vec3 angular_velocity;       ///< [rad/s] (a saved bed's spins; 0 for new particles)
};

/// The scene keys of the box faces x-, x+, y-, y+, z-, z+ (Scene::Dem::walls).
inline constexpr std::array<const char*, 6> kWallKeys = {"dem.walls.x_min", "dem.walls.x_max", "dem.walls.y_min",
                                                         "dem.walls.y_max", "dem.walls.z_min", "dem.walls.z_max"};

/// Gas condition on a pair of side walls.
enum class WallCondition { kNoSlip, kFreeSlip };
/// Preconditioner of the `mac` model's pressure solve.
enum class Preconditioner { kMultigrid, kJacobi };
/// Options of a model that cgcosim does not know, passed to its service as text
/// (`fluid.options`, `dem.options`; docs/PROTOCOL.md).
using ModelOptions = std::map<std::string, std::string>;

struct Scene {
  std::string text;            ///< the scene after overrides, as YAML
  std::string hash;            ///< hex digest of `text`
  /// Hex digest of `text` without the keys that cannot change a run's results
  /// (result_free_keys()): a finished run with the same result_hash is the run of this scene
  /// (scripts/sweep and scripts/study keep it).
  std::string result_hash;
  /// Hex digest of `text` without the keys a resumed run may change (resume_free_keys()):
  /// a checkpoint continues only a scene with the same resume_hash.
  std::string resume_hash;
  std::string name, description;

  Vec3 box_lo, box_hi;         ///< the domain [m]

  struct Gas {
    double density = 1.2;            ///< [kg/m^3]
    double viscosity = 1.8e-5;       ///< [Pa s]
    Vec3 velocity;                   ///< uniform gas velocity (model `uniform`) [m/s]
    double inflow_velocity = 0.0;    ///< superficial inflow over the base [m/s]
    /// (time [s], superficial velocity [m/s]) points, linear between them; empty: the
    /// constant inflow_velocity.
    std::vector<std::pair<double, double>> inflow_schedule;
  } gas;

  struct Fluid {
    std::string model = "none";      ///< "none": no fluid service (DEM only)
    std::array<int, 3> cells{1, 1, 1};
    double pressure_tolerance = 1e-8;
    int max_iterations = 1000;
    int threads = 0;
    bool convection = true;
    bool implicit_exchange = true;
    WallCondition wall_x = WallCondition::kNoSlip, wall_z = WallCondition::kNoSlip;
    Preconditioner preconditioner = Preconditioner::kMultigrid;
    ModelOptions options;            ///< for a model outside this scene's keys
  } fluid;

  struct Dem {
    Vec3 gravity{0.0, -9.81, 0.0};
    std::string contact_law = "linear_spring_dashpot";  ///< a law the DEM service offers
    /// The DEM program (dem.engine): "native" (dem_service) or "lammps" (dem_lammps over MPI).
    std::string engine = "native";
    double k_n = 1e4, restitution = 0.5, friction = 0.1, k_t_ratio = 2.0 / 7.0;
    double damping_t_ratio = 2.0 / 7.0;  ///< C_t / C_n
    double skin = 0.0;               ///< neighbour-list skin [m]; 0: the DEM decides
    bool rotation = true;            ///< false: no particle spins
    double time_step = 0.0;          ///< 0: the DEM picks time_step_fraction x its contact time
    double time_step_fraction = 0.05;
    /// A planar wall on each box face (kWallKeys); a face without one is open: a particle
    /// whose centre passes it leaves the domain and is removed (counted, not an error).
    std::array<bool, 6> walls{true, true, true, true, true, true};
    int threads = 0;
    ModelOptions options;            ///< for a DEM engine's own options
    /// Contacts of coarse grains (dem.coarse_contact_scaling): false, the scene's k_n at
    /// every s (the paper's runs); true, k_n times kappa = (d_c/d_f)^3, the particles'
    /// common kappa (PAPER.md §1). k_t = k_t_ratio k_n follows, and so does C_n, which the
    /// DEM derives from the restitution and the (kappa times larger) mass.
    bool kappa_scaled_contacts = false;
    double kappa = 1.0;
    /// The normal stiffness the DEM is given [N/m].
    double contact_k_n() const { return kappa_scaled_contacts ? kappa * k_n : k_n; }
  } dem;

  /// The initial particles: the explicit list, then the lattice fill, or a saved bed.
  std::vector<ParticleSpec> particles;
  std::string particles_file;        ///< the saved bed they were read from ("" if none)
  double saved_bed_stiffness = 0.0;  ///< the dem.stiffness that bed was made with [N/m]; 0: unknown

  struct Coupling {
    /// Coupling step = fluid step [s]; with `adaptive`, the longest (coupling.max_interval),
    /// which the run divides by 2^level (guards.hpp, choose_interval and IntervalControl).
    double interval = 1e-3;
    bool adaptive = false;           ///< coupling.interval: auto
    double max_interval = 4e-3;      ///< coupling.max_interval [s]
    std::string drag_law = "single_sphere_dalla_valle";
    std::string scheme = "serial";   ///< serial (staggered) | parallel (Jacobi)
    bool linearised_drag = false;    ///< DEM re-evaluates beta_i (u_i - v) every substep
    std::string porosity_scheme = "auto";  ///< centre | divided | smoothed | auto
    double smoothing_length = 0.0;   ///< of the `smoothed` scheme; 0: 2.5 diameters [m]
    double porosity_floor = 0.1;     ///< lower bound of the mapped porosity (counted)
  } coupling;

  struct Run {
    double duration = 1.0;           ///< simulated time [s]
    double step_timeout = 120.0;     ///< longest wait for one answer [s]
    double connect_timeout = 30.0;   ///< longest wait for services to say Hello [s]
    double checkpoint_interval = 0.0;  ///< simulated time between checkpoints [s]; 0: none
    double settle_speed = 0.0;       ///< stop once the rms particle speed is below [m/s]; 0: never
    double settle_min_time = 0.0;    ///< ... but not before this time [s]
    /// Stop once the named series are known to a relative tolerance (coupling/statistics.hpp);
    /// run.duration is then the longest run.
    struct StopWhen {
      bool enabled = false;
      std::vector<std::string> series{"bed_pressure_gradient"};
      double tolerance = 0.01;       ///< relative standard error, or relative change over the window
      double min_time = 0.05;        ///< never before [s]
      double window = 0.1;           ///< of the steady test [s]
    } stop_when;
    /// What a run may skip (run.skip.*; DESIGN.md "Skipping"): sleeping particles in the DEM.
    /// Re-mapping an unchanged bed and resending it are always skipped (they are exact).
    struct Skip {
      bool sleep = false;           ///< quiescent particles sleep (dem_core Sleep)
      double sleep_speed = 1e-3;    ///< quiescent below this speed [m/s]
      double sleep_force = 0.02;    ///< ... and this net force over the weight [-]
      double sleep_time = 5e-3;     ///< ... for this long [s]
      double wake_force = 0.01;     ///< wake when the force on it moves by this x weight [-]
      double sleep_batch = 0.2;     ///< none sleeps before this fraction of all is quiescent [-]
      bool steady_gas = false;      ///< hold the gas while it and the bed are steady (gas_hold.hpp)
      double gas_tolerance = 1e-5;  ///< relative change per step below which the gas is steady [-]
      double gas_max_hold = 0.05;   ///< longest hold before one step is solved again [s]
      bool quiet_steps = true;      ///< no messages in a step in which nothing can change
    } skip;
  } run;

  struct Measure {
    /// Heights of the two pressure probes for the bed pressure gradient [m] (fluid runs).
    double probe_low = 0.02, probe_high = 0.12;
  } measure;

  struct Output {
    double frame_interval = 0.1;     ///< [s]
    std::vector<long long> track;    ///< particle ids whose position and velocity are series
  } output;

  bool needs_fluid() const { return fluid.model != "none"; }
  /// The gas grid: fluid.cells over the box.
  Grid grid() const { return {fluid.cells[0], fluid.cells[1], fluid.cells[2], box_lo, box_hi}; }
  /// A box face without a wall: particles may leave the domain (and are removed).
  bool open_domain() const {
    for (bool w : dem.walls)
      if (!w) return true;
    return false;
  }
};

/// The most coupling steps a scene may ask for (run.duration / coupling.interval): time
/// is counted in 64-bit ticks, several per step, and each step takes at least a round
/// trip of messages (0.1 ms), so 10^12 steps are 3 years of wall time.
constexpr double kMaxCouplingSteps = 1e12;

/// The estimated resident memory of a run's three processes [bytes], checked at --check
/// against what the machine has (all three run on it under scripts/run). Per particle
/// and per cell, from measured runs with room to spare: dem_service peaked at 748 bytes a
/// grain (VmHWM, 1,037,400 grains of the tiled 6 mm bed agitated so that the neighbour list
/// is rebuilt, bench/dem/service_memory/run 10, 2026-12-17; 939 before the State was
/// streamed; docs/SCALING.md), so 1.2 kB, which also holds what sleeping adds (the pair
/// forces and the service's copy of the particles); the coupler holds the particle
/// state, forces, mapping weights and its messages (459 bytes a grain in that DEM-only
/// run; 1 kB leaves room for the gas's mapping); the fluid its fields and the multigrid's
/// levels.
struct MemoryEstimate {
  struct Rate {
    double per_particle, per_cell;  ///< [bytes]
  };
  static constexpr Rate kCoupler{1000.0, 400.0}, kDem{1200.0, 0.0}, kFluid{0.0, 1000.0};
  static constexpr double kFixed = 32.0 * 1024 * 1024;  ///< a process with no data [bytes]
  double coupler = 0.0, dem = 0.0, fluid = 0.0;         ///< [bytes]
  double total() const { return coupler + dem + fluid; }
};

/// The estimate for `particles` particles and `cells` gas cells (`fluid`: a fluid service runs).
MemoryEstimate estimate_memory(double particles, double cells, bool fluid);

/// nx * ny * nz of fluid.cells, as a double (no overflow).
double cell_total(const std::array<int, 3>& cells);

/// The largest message a run of `scene` sends or receives [bytes] (plumbing::
/// largest_message_bytes of its particles and cells): ZeroMQ's limit on every socket.
std::uint64_t largest_message(const Scene& scene);

/// Reads and validates the scene at `path` after `--set key=value` overrides. Throws
/// InputError (exit 2) naming the field.
Scene load_scene(const std::string& path, const std::vector<std::string>& sets = {});

/// Reads and validates a parsed document (`origin` names it in messages).
Scene read_scene(const YAML::Node& doc);

/// The scene keys that do not change a run's results: the thread counts (results are
/// bit-identical for any), the timeouts and the checkpoint interval (a checkpoint, or a
/// timeout that does not fire, changes no state).
const std::vector<std::string>& result_free_keys();

/// The scene keys a resumed run may change from the run that wrote its checkpoint (a
/// longer run.duration to go on further, other timeouts, other thread counts: results do
/// not depend on them).
const std::vector<std::string>& resume_free_keys();

/// The run.stop_when rule of `scene`, its horizon run.duration.
coupling::StopRule stop_rule(const Scene& scene);

/// Every scene key with its type, default, range, unit and meaning.
std::vector<plumbing::Declaration> scene_declarations();


}  // namespace cgc::coupler
