#pragma once
// Contact laws: what dem_core needs from a law, and the registry of those it is compiled
// for. The solver picks its law by name (Params::contact_law, scene key dem.contact_law)
// once per Solver; every pass over the contacts is compiled for that law's type, so the
// contact loop calls the law's kernel inline, with no virtual call per contact (one
// virtual call per advance(), solver.cpp).
//
// The contract of a law. A law is a copyable type L, written in one header of its own
// (dem/linear_spring_dashpot.hpp is the first), that provides:
//
//   static L from(const ContactParams& c);
//       The coefficients that are the same for every contact, derived from the user's
//       parameters. `c` has passed checked_law() (k_n > 0, e in (0, 1], mu >= 0, ...);
//       a law that reads more may throw InputError naming the scene key.
//
//   struct Pair;  Pair pair(double m_eff, double r_eff) const;
//       The constants of one contact that depend on its two bodies, for a pair of
//       effective mass m_eff = m_i m_j / (m_i + m_j) [kg] and effective radius
//       r_eff = r_i r_j / (r_i + r_j) [m]; a wall contact passes the particle's m and r
//       (an infinitely heavy, flat wall). The solver computes them for every listed pair
//       at each neighbour-list rebuild and keeps them in a vector of Pair, and for each
//       wall contact when it is met: put there what would otherwise cost a division or a
//       square root per contact and step.
//
//   ContactForce force(const Pair& pair, const Vec3& n, double delta, const Vec3& v_rel,
//                      const Vec3& v_move, Vec3& xi, double dt_hist) const;
//       The kernel: the force on body i of a contact with unit normal `n` (pointing from
//       the other body to i) and overlap `delta` > 0 [m]. `v_rel` [m/s] is the velocity
//       of i's contact point relative to the other body's at the end of the step
//       (predicted, for the dashpots; solver.cpp); `v_move` [m/s] is the same at mid-step,
//       which is what moves the positions over `dt_hist` [s] (0 at set-up: no step
//       behind). `xi` [m] is the contact's tangential history, owned by the solver: zero
//       at first touch, carried over neighbour-list rebuilds (a zero xi is not carried),
//       reset to zero when the bodies part; the law advances it and may reset it (sliding).
//       The contact point is mid-overlap; the solver derives the torques from the
//       returned tangential part. Called once per touching pair or wall per step, from
//       several threads at once: it must not write anything but `xi`. The solver calls it
//       in a loop over a batch of pairs (solver.cpp, PairBatch), which the compiler
//       vectorises only if the kernel has no branch: compute each alternative and pick
//       with ternaries or select() (core/vec3.hpp). A law with branches gives the same
//       results, one contact at a time.
//
//   ContactForce frictionless_force(const Pair& pair, const Vec3& n, double delta,
//                                   const Vec3& v_rel) const;            (optional)
//       The kernel at zero friction: what force() returns when mu = 0, without the
//       history. A law that has it is run, for a scene with dem.friction = 0, by a solver
//       that keeps no tangential history and sums no contact torques (Tangential::kNone);
//       the motion is that of force() at mu = 0, bit for bit.
//
//   double elastic_energy(const Pair& pair, double delta, const Vec3& xi) const;
//       The energy stored in a contact of overlap `delta` [m] and history `xi` [m] [J]
//       (Diagnostics::elastic_energy).
//
//   static double contact_time(const ContactParams& c, double m_eff);
//       The duration t_c [s] of a contact of effective mass `m_eff` [kg]: the default step
//       and choose_time_step() are fractions of t_c of the lightest pair (m_eff = m_min / 2).
//
//   static double stable_time_step(const ContactParams& c,
//                                  const std::vector<Particle>& particles);
//       The largest step [s] at which the solver's scheme (velocity Verlet, dashpots fed
//       the predicted velocity; solver.cpp) stays stable for a dense packing of these
//       particles. The solver refuses a larger dt; choose_time_step() keeps below it.
//       InputError on "particles" when there are none (lightest_mass does that).
//
// A new law (Hertz-Mindlin, a coarse-grain scaling of another law...) is that header plus
// one registration line in contact_laws() (solver.cpp, beside the #include of the header):
//   r.add("name", &law_entry<L>, "what it is");
// The parameters it needs beyond ContactParams go into ContactParams, with their scene
// keys.
#include <memory>
#include <vector>

#include "core/registry.hpp"
#include "core/vec3.hpp"
#include "dem/solver.hpp"

namespace cgc::dem {

/// Force on the first body of a contact [N] and its tangential part [N].
struct ContactForce {
  Vec3 total;
  Vec3 tangential;
};

/// The solver's state with its passes compiled for one law (solver.cpp; internal to
/// dem_core).
struct LawEngine;

/// What the solver assembles of the tangential part of the contacts, from the scene: all of
/// it; the forces without the torques when every spin is frozen (dem.rotation = false,
/// where a torque changes nothing); or nothing at zero friction (a law with a
/// frictionless_force).
enum class Tangential {
  kFull,      ///< tangential springs, forces and torques
  kNoTorque,  ///< springs and forces, no torques
  kNone,      ///< none: no history, no tangential force, no torque
};

/// A contact law as the registry makes it: the functions of one law type L, bound by
/// law_entry<L> (solver.cpp).
struct ContactLawEntry {
  /// L::contact_time: t_c [s] of a contact of effective mass `m_eff` [kg].
  double (*contact_time)(const ContactParams& c, double m_eff) = nullptr;
  /// L::stable_time_step: the stable bound [s] for a dense packing of `particles`.
  double (*stable_time_step)(const ContactParams& c,
                             const std::vector<Particle>& particles) = nullptr;
  /// A solver (state and passes) for L with the coefficients L::from(c) (internal), with
  /// or without `rotation` (Params::rotation).
  std::unique_ptr<LawEngine> (*engine)(const ContactParams& c, bool rotation) = nullptr;
};

/// The contact laws by scene name (dem.contact_law): `linear_spring_dashpot`.
const Registry<ContactLawEntry>& contact_laws();

/// The law called `params.contact_law`, after checking the contact parameters: InputError
/// on the scene key of the first bad one (dem.contact_law with the valid names, then
/// dem.stiffness, dem.restitution, dem.friction, dem.tangential_stiffness_ratio,
/// dem.tangential_damping_ratio), with the value.
ContactLawEntry checked_law(const Params& params);

/// The lightest particle mass [kg] (density x 4/3 pi r^3, as the solver's masses);
/// InputError on "particles" naming `who` when there are none.
double lightest_mass(const std::vector<Particle>& particles, const char* who);

}  // namespace cgc::dem
