#pragma once
// dem_core: the discrete element solver of PAPER.md §2. It knows particles, contacts,
// walls, gravity and an external force per particle; nothing of gas or coarse graining.
//
// Contract with the service adapter (dem_service/service.cpp): every array in this
// public API is indexed by particle id, 0..N-1 in the order the particles were given.
// Any internal reordering (by cell, for locality) stays hidden behind it.
#include <cstddef>
#include <vector>

#include "core/ticks.hpp"
#include "core/vec3.hpp"

namespace cgc::dem {

/// The contact law's parameters in physical terms (PAPER.md Table 1); damping and
/// contact time are derived from them.
struct ContactParams {
  double k_n = 1.0e4;          ///< normal spring stiffness [N/m]
  double restitution = 0.5;    ///< normal coefficient of restitution e, in (0, 1]
  double friction = 0.1;       ///< Coulomb friction coefficient mu
  double k_t_ratio = 2.0 / 7.0;  ///< tangential stiffness k_t / k_n
};

/// Planar walls on the faces of an axis-aligned box.
struct Walls {
  Vec3 lo, hi;                 ///< box corners [m]
  bool enabled[6] = {true, true, true, true, true, true};  ///< x-, x+, y-, y+, z-, z+
};

struct Params {
  Vec3 gravity{0.0, -9.81, 0.0};  ///< [m/s^2]
  ContactParams contact;
  Walls walls;
  double dt = 0.0;                ///< DEM time step [s]
};

/// One particle as given at set-up (or read back from a saved bed).
struct Particle {
  Vec3 position;                  ///< [m]
  Vec3 velocity;                  ///< [m/s]
  Vec3 angular_velocity;          ///< [rad/s]
  double radius = 0.0;            ///< [m]
  double density = 0.0;           ///< [kg/m^3]
};

/// Bulk diagnostics of the current state.
struct Diagnostics {
  double kinetic_energy = 0.0;    ///< translational + rotational [J]
  double max_overlap_ratio = 0.0; ///< largest overlap / diameter of the pair
  double mean_contacts = 0.0;     ///< contacts per particle (walls excluded)
  double bed_height = 0.0;        ///< top of the particle bed [m]
};

/// Contact duration of a linear spring-dashpot pair of effective mass `m_eff`
/// (PAPER.md §2): t_c = pi / (omega_0 sqrt(1 - zeta^2)).
double contact_time(const ContactParams& c, double m_eff);

class Solver {
 public:
  Solver(const Params& params, std::vector<Particle> particles);

  std::size_t size() const { return n_; }
  const Params& params() const { return params_; }
  Tick steps_done() const { return steps_; }

  /// External force on each particle (by id) [N], held constant until the next call.
  void set_external_forces(const std::vector<Vec3>& force);

  /// Advances `steps` DEM steps of params().dt.
  void advance(Tick steps);

  std::vector<Vec3> positions() const;
  std::vector<Vec3> velocities() const;
  std::vector<double> radii() const;
  Diagnostics diagnostics() const;

 private:
  Params params_;
  std::size_t n_ = 0;
  Tick steps_ = 0;
  std::vector<Vec3> x_, v_, w_, f_ext_;
  std::vector<double> r_, m_;
};

}  // namespace cgc::dem
