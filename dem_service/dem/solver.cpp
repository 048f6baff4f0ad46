// The DEM solver. One step (velocity Verlet; Allen & Tildesley 2017 §3.2.1, as LAMMPS
// fix nve/sphere):
//   1. half kick with the forces of the previous step, drift a full step;
//   2. rebuild the neighbour list if a particle has moved half the skin (sorting the
//      particles by cell and carrying every contact's tangential spring over);
//   3. the contact forces, in one pass over the particles in memory order: particle i
//      evaluates the listed pairs (i, j), j > i, adds each force to its own sum at once
//      and takes it off j's, so that when i's row is done every pair of i has been
//      summed; i then adds its walls and takes its second half kick. Each thread owns a
//      block of consecutive particles; the few pairs whose j lies in a later block are
//      evaluated first, in parallel, and summed into both particles in their place.
// Every particle's force is so summed in one order whatever the blocks: the pairs it is
// second in, by pair index, then its own, by pair index, then its walls. Results are
// therefore bit-identical for any number of threads (DESIGN.md, Conventions), and no force
// is stored per pair.
//   Within a block the rows go in batches of consecutive rows (PairBatch, batched_rows):
// their touching pairs are gathered into one array per component and the contact kernel
// runs over them in one loop that the compiler vectorises (eight contacts at once with
// AVX-512, four with AVX2, two with SSE2; the law is written without branches for it), and
// then each row sums its pairs in order and is kicked. The kernel does the same IEEE
// operations on each contact as the scalar code (no FMA: dem_core is built with
// -ffp-contract=off; no reassociation), so the results are the same bits whichever the
// vector width.
//
// The dashpots see a predicted full-step velocity v(t+dt) ~ v(t+dt/2) + dt/2 a(t)
// (Groot & Warren 1997, J. Chem. Phys. 107:4423, lambda = 1/2) rather than the half-step
// velocity LAMMPS uses: that removes the O(dt) restitution bias of the lagging dashpot
// (4 % at t_c / 20 for e = 0.5) and makes the contact time exact to 3e-4 at t_c / 20.
// The linearised drag is integrated with the trapezoidal rule, implicitly in the second
// half kick, so it is stable for any beta.
//
// The contact law (contact.hpp) is a template parameter: EngineFor<Law, T> is the solver's
// state with the law and its per-pair constants, and its passes over the contacts
// (rebuild, forces, the sleeping passes, elastic_energy) are compiled for that law. The law is
// chosen once per Solver (contact_laws(), below); a whole advance() is one virtual call and
// the law's kernel is inline in the contact loop. T (contact.hpp, Tangential) leaves out
// what a scene does not use: the torques when every spin is frozen (dem.rotation = false),
// and the tangential history with them at zero friction, where the Coulomb bound is zero.
//
// Sleeping particles (Params::sleep; the "Sleeping" section below) are held at rest and
// not integrated; while none sleeps, every pass is the one described above. On the steps
// before a look for particles to put to sleep, every pair force is stored (pf) for the
// pairs that may be held next. The held pairs (both particles asleep) of a sleeping
// particle are summed once, when the held set changes (held_f), and no pass visits them.
// While some sleep, with more than half of the particles live, step 3 walks every live row
// as above; with fewer, the live particles' pair forces (pf, ptj) are evaluated in batches
// of live rows through the same kernel (pair_forces) and summed per particle in a second
// pass over them (sum_forces). The watch of the particles that may fall asleep (finish)
// looks every watch_every-th step, four times in the shortest contact time.
#include "dem/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <sstream>

#include "core/bytes.hpp"
#include "core/error.hpp"
#include "core/sphere.hpp"
#include "dem/bed.hpp"
#include "dem/contact.hpp"
#include "dem/linear_spring_dashpot.hpp"
#include "dem/neighbour.hpp"
#include "dem/reduce.hpp"
#include "dem/walls.hpp"

namespace cgc::dem {
namespace {

// Below this many particles a step is a few microseconds of work and OpenMP's fork/join
// (several per step) would cost more than it saves: run on one thread. Results do not
// depend on the thread count either way.
constexpr std::size_t kParallelMin = 2048;

int thread_count(const Params& p, std::size_t n) {
  if (n < kParallelMin) return 1;
  return p.threads > 0 ? p.threads : omp_get_max_threads();
}

// The three wall springs of one particle (one per axis; walls.hpp).
struct WallSprings {
  Vec3 axis[3];
};

// a[new] = a[order[new]] for a per-particle array; `order` may leave slots out (the
// particles removed), and `a` then shrinks to its length.
template <typename T>
void permute(std::vector<T>& a, const std::vector<std::uint32_t>& order, int threads) {
  const std::size_t n = order.size();
  std::vector<T> out(n);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::size_t k = 0; k < n; ++k) out[k] = a[order[k]];
  a.swap(out);
}

// Checks `p` and `particles` (InputError on the scene key) and returns the law.
ContactLawEntry validate(const Params& p, const std::vector<Particle>& particles) {
  const ContactLawEntry law = checked_law(p);
  auto bad = [](const std::string& field, const std::string& what, double got) {
    std::ostringstream m;
    m << what << ", got " << got;
    throw InputError(field, m.str());
  };
  if (!(p.skin >= 0.0) || !std::isfinite(p.skin)) bad("dem.skin", "must be >= 0 m", p.skin);
  if (p.threads < 0) bad("dem.threads", "must be >= 0", p.threads);
  if (particles.size() >= std::numeric_limits<std::uint32_t>::max())
    bad("particles", "too many particles", static_cast<double>(particles.size()));
  double r_max = 0.0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Particle& q = particles[i];
    const std::string at = "particles[" + std::to_string(i) + "]";
    if (!(q.radius > 0.0) || !std::isfinite(q.radius)) bad(at + ".radius", "must be > 0 m", q.radius);
    if (!(q.density > 0.0) || !std::isfinite(q.density))
      bad(at + ".density", "must be > 0 kg/m^3", q.density);
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite(q.position[a]) || !std::isfinite(q.velocity[a]) ||
          !std::isfinite(q.angular_velocity[a]))
        bad(at, "position and velocities must be finite", q.position[a]);
    r_max = std::max(r_max, q.radius);
  }
  for (int a = 0; a < 3; ++a)
    if (p.walls.enabled[2 * a] && p.walls.enabled[2 * a + 1] &&
        !(p.walls.hi[a] - p.walls.lo[a] > 2.0 * r_max)) {
      std::ostringstream m;
      m << "the box must be wider than the largest diameter " << 2.0 * r_max << " m along axis "
        << a;
      bad("dem.walls", m.str(), p.walls.hi[a] - p.walls.lo[a]);
    }
  if (!(p.dt > 0.0) || !std::isfinite(p.dt)) bad("dem.time_step", "must be > 0 s", p.dt);
  if (p.sleep.enabled) {
    const Sleep& z = p.sleep;
    if (!(z.speed >= 0.0) || !std::isfinite(z.speed)) bad("run.skip.sleep_speed", "must be >= 0 m/s", z.speed);
    if (!(z.force >= 0.0) || !std::isfinite(z.force)) bad("run.skip.sleep_force", "must be >= 0", z.force);
    if (!(z.time >= 0.0) || !std::isfinite(z.time)) bad("run.skip.sleep_time", "must be >= 0 s", z.time);
    if (!(z.wake_force >= 0.0) || !std::isfinite(z.wake_force))
      bad("run.skip.wake_force", "must be >= 0", z.wake_force);
    if (!(z.batch >= 0.0 && z.batch <= 1.0)) bad("run.skip.sleep_batch", "must be in [0, 1]", z.batch);
    if (!(dot(p.gravity, p.gravity) > 0.0))
      bad("run.skip.sleep", "sleeping measures forces against the weight: it needs gravity", 0.0);
  }
  if (!particles.empty()) {
    const double bound = law.stable_time_step(p.contact, particles);
    if (p.dt > bound) {
      const double t_c = default_time_step(p, particles, 1.0);
      std::ostringstream m;
      m << "dt = " << p.dt << " s exceeds the stability bound " << bound << " s (= "
        << bound / t_c << " t_c, t_c = " << t_c
        << " s the contact time of the lightest pair); the default is t_c / 20 = " << t_c / 20.0
        << " s";
      throw InputError("dem.time_step", m.str());
    }
  }
  return law;
}

}  // namespace

// The solver's state, whatever the contact law (internal to this file).
struct SolverState {
  WallSet walls;
  Vec3 g;
  Walls box;
  double dt = 0.0, skin = 0.0, r_max = 0.0;
  bool drag = false;
  int nt = 1;  // threads of the current call
  std::size_t builds = 0;
  Tick step_now = 0;  // the step being taken (Solver::steps_done after it)

  // An open domain (Walls::remove_leaving with a face absent): the particles that left,
  // removed at the rebuild their leaving triggers (see rebuild()). Their ids' slot is kGone.
  static constexpr std::uint32_t kGone = ~std::uint32_t{0};
  bool any_open = false;
  std::vector<Removal> gone;
  // The open face whose plane the centre `p` has passed, or -1.
  int left_face(const Vec3& p) const {
    for (int a = 0; a < 3; ++a) {
      if (!walls.has_lo[a] && p[a] < box.lo[a]) return 2 * a;
      if (!walls.has_hi[a] && p[a] > box.hi[a]) return 2 * a + 1;
    }
    return -1;
  }

  // Per particle, in memory order (sorted by cell at each rebuild).
  std::vector<std::uint32_t> id;    // particle id of each slot
  std::vector<std::uint32_t> slot;  // slot of each id
  std::vector<Vec3> x, v, w;        // [m], [m/s], [rad/s]
  std::vector<Vec3> fc, tc;         // contact + wall force [N] and torque [N m] of the last step
  std::vector<Vec3> f_ext, u;       // external force [N], gas velocity of the drag [m/s]
  std::vector<Vec3> x_build;        // position at the last rebuild [m]
  std::vector<Vec3> vp, wp;         // predicted full-step velocities for the dashpots
  std::vector<double> r, m, inv_m, inv_i, beta;  // [m], [kg], [1/kg], [1/(kg m^2)], [kg/s]
  // The wall springs [m] of the particles near a wall, those that can touch one before the
  // next rebuild (place_wall_springs): wall_at[slot] is the entry of wall_xi, or kFar. The
  // others are not tested against the walls at all.
  static constexpr std::uint32_t kFar = ~std::uint32_t{0};
  std::vector<std::uint32_t> wall_at;
  std::vector<WallSprings> wall_xi;
  // At a rebuild, once the particles are in their new order (order[new] = old slot): an
  // entry of wall_xi for each particle within r + skin of a present wall, its spring
  // carried. A particle moves less than skin / 2 between rebuilds, so no other touches one.
  void place_wall_springs(const std::vector<std::uint32_t>& order);

  // Sleeping particles (Params::sleep), per slot; see the Sleep section below.
  Sleep sleep;
  std::uint32_t sleep_window = 0;      // steps a particle must stay quiescent
  // Steps between two looks at each particle's motion (finish's watch): a fraction of the
  // shortest contact time, so that no contact begins and ends unseen between two looks.
  std::uint32_t watch_every = 1;
  Tick check_every = 1;                // steps between two looks for particles to put to sleep
  Tick since_check = 0;
  double speed2 = 0.0, accel2 = 0.0;   // squared limits: speed [m^2/s^2], net acceleration
  double wake2 = 0.0;                  // (wake_force |g|)^2 [m^2/s^4]
  double g2 = 0.0;                     // |g|^2 [m^2/s^4]
  std::vector<std::uint8_t> asleep;    // 1: asleep
  // 1: processed each step: awake, or asleep with an awake listed partner (whose pair
  // forces it must watch). Every sleeping particle with an awake partner is live.
  std::vector<std::uint8_t> live;
  std::vector<std::uint32_t> live_list;  // the live slots, ascending
  bool live_dirty = true;                // live changed since live_list was built
  std::vector<std::uint8_t> wake;      // set by sum_forces: the force on it changed
  std::vector<std::uint32_t> marked;   // wake_marked()'s list of the marked sleepers
  std::vector<std::uint32_t> roused;   // wake_marked()'s list of those it woke
  std::vector<std::uint32_t> quiet;    // quiescent steps in a row (watch_every per look), up to sleep_window
  std::vector<Vec3> fc_rest, ext_rest;  // contact and external force when it fell asleep [N]
  std::vector<double> load_limit2;     // (wake_force x its load, Sleep section)^2 [N^2]
  std::vector<Vec3> fw;                // wall force of the last step it was awake [N]
  // The held pair forces on a sleeping particle summed once (held_sum; 0 while awake): the
  // passes add this in place of each held pair. A sleeping particle that is not live has
  // no other force but its wall force: its fc is held_f + fw, set where held_f is.
  std::vector<Vec3> held_f;            // [N]
  std::size_t n_asleep = 0;
  SleepStats sleep_stats;
  std::uint64_t revision = 0;
  // The diagnostics of the held part (pairs of two sleeping particles, sleeping particles at
  // walls), which only change when a particle falls asleep or wakes or the list is rebuilt
  // (held_version counts those).
  std::uint64_t held_version = 0;
  mutable std::uint64_t held_cached = ~std::uint64_t{0};
  mutable std::size_t held_contacts = 0;
  mutable double held_worst = 0.0;
  mutable std::size_t held_who = 0;  // the lowest id whose held ratio is held_worst
  // The last diagnostics without the elastic energy, and the revision they are of: a bed
  // asleep throughout gives the same ones without a pass over its particles and pairs.
  mutable std::uint64_t diag_cached = ~std::uint64_t{0};
  mutable Diagnostics diag;

  // Per listed pair.
  PairList pairs;
  std::vector<Vec3> xi;     // tangential spring, i relative to j [m]
  // Kept only with sleeping (empty otherwise): what the held pairs and the live passes read,
  // written by every live pass and, while all are awake, by the steps that look for
  // particles to put to sleep.
  std::vector<Vec3> pf;     // force on i [N] (j gets -pf)
  std::vector<Vec3> ptj;    // torque on j [N m] (empty when no torques are summed)

  // The threads' blocks of the fused force pass (forces(), step 3 above): block b holds the
  // slots [block_start[b], block_start[b + 1]). `crossing`: the listed pairs whose second
  // particle lies in a later block than the first, ascending; block_cross[b] is the first
  // of them in block b's rows. Per cross pair, evaluated before the blocks: the force on i
  // and n x F_t times i's and j's lever arms. Derived from the pair list and the thread
  // count (split_blocks), so not in checkpoints.
  std::vector<std::uint32_t> block_start, block_cross, crossing;
  std::vector<Vec3> cross_f, cross_ti, cross_tj;
  int blocks_for = 0;            // the thread count they were split for (0: none yet)
  std::size_t blocks_build = 0;  // the neighbour build they were split for
  void split_blocks();

  double kick_drift();
  // Records the particles that left through an open face (appending to `gone`, their ids'
  // slot set to kGone) and returns the slots of those that stay, ascending.
  std::vector<std::uint32_t> remove_leaving();
  // Checkpoints (Solver::save): every member a later step reads, in one order (image()).
  template <typename IO, typename S>
  static void image(IO& io, S& s);
  void save(ByteWriter& o) const;
  void load(ByteReader& in);
  // Sleeping (the Sleep section below).
  Vec3 rest_force(std::size_t i) const {
    return drag ? f_ext[i] + beta[i] * u[i] : f_ext[i];
  }
  // The wake test of a sleeping particle (Sleep section).
  bool force_moved(std::size_t i) const {
    const Vec3 de = rest_force(i) - ext_rest[i];
    const Vec3 dc = fc[i] - fc_rest[i];
    return dot(de, de) > wake2 * m[i] * m[i] || dot(dc, dc) > load_limit2[i];
  }
  // A sleeping particle's step, its pair forces summed (f): its force now (with its held
  // wall force), marked to wake when that has moved (only a live one's can).
  void hold(std::size_t i, const Vec3& f) {
    fc[i] = (f + held_f[i]) + fw[i];
    wake[i] = live[i] && force_moved(i) ? 1 : 0;
  }
  // Asleep with no awake listed partner: every pair of it held, so no pass walks its row and
  // its force is held whole (held_f + fw, set by held_sum).
  bool held_whole(std::size_t i) const { return asleep[i] && !live[i]; }
  // held_f[i] from the pairs of i whose partner sleeps too, i first then i second, each in
  // pair order (the same sum whatever the threads and whoever asks); a sleeping particle
  // that is not live gets its fc from it.
  void held_sum(std::size_t i) {
    Vec3 f{};
    if (asleep[i]) {
      for (std::uint32_t p = pairs.row_start[i]; p < pairs.row_start[i + 1]; ++p)
        if (asleep[pairs.second[p]]) f += pf[p];
      for (std::uint32_t k = pairs.rev_start[i]; k < pairs.rev_start[i + 1]; ++k) {
        const std::uint32_t p = pairs.rev_pair[k];
        if (asleep[pairs.first[p]]) f -= pf[p];
      }
      if (held_whole(i)) fc[i] = f + fw[i];
    }
    held_f[i] = f;
  }
  void held_sums();  // held_sum of every particle
  void wake_on_forces();
  void wake_marked();
  void fall_asleep();
  void mark_live();
  void build_live_list();
  void after_step();
  // Overlap of pair p [m] (<= 0: apart).
  double overlap(std::size_t p) const {
    const Vec3 d = x[pairs.first[p]] - x[pairs.second[p]];
    return r[pairs.first[p]] + r[pairs.second[p]] - std::sqrt(dot(d, d));
  }
  bool touching(std::size_t p) const {
    const std::uint32_t i = pairs.first[p], j = pairs.second[p];
    const Vec3 d = x[i] - x[j];
    const double rs = r[i] + r[j];
    return dot(d, d) < rs * rs;
  }
};

// The solver for some contact law: its state and the passes that depend on the law, one
// virtual call per advance() or diagnostics(), none per contact.
struct LawEngine : SolverState {
  virtual ~LawEngine() = default;
  /// The first neighbour list and the forces at t = 0 (the state set up, nothing listed).
  virtual void start() = 0;
  /// Advances `steps` steps.
  virtual void advance(Tick steps) = 0;
  /// The energy stored in the contacts, pairs and walls [J] (Diagnostics).
  virtual double elastic_energy(int threads) const = 0;
  /// The law's per-pair constants, for checkpoints.
  virtual void save_law(ByteWriter& o) const = 0;
  virtual void load_law(ByteReader& in) = 0;
};

namespace {

// The touching pairs of a few consecutive rows, laid out for the contact kernel: one array
// per component, so that the loop over them is vectorised (the compiler evaluates two or
// four contacts at once). Each listed pair of the rows that touches or crosses is an entry,
// in row and pair order; an entry that touches is a slot of the batch, a cross pair (its
// force evaluated before the blocks) is marked kCross. A pair of two sleeping particles is
// no entry unless it crosses (its force is held, in held_f).
// A batch lives on the stack of one call; only the law's per-pair constants (pc) are
// initialised there.
template <typename Pair>
struct PairBatch {
  static constexpr std::uint32_t kSize = 128;  // listed pairs of the rows at most
  static constexpr std::uint32_t kCross = ~0u;
  // Entries.
  std::uint32_t pair[kSize], second[kSize], slot[kSize];
  // Slots: in (and the spring, in and out).
  double dx[kSize], dy[kSize], dz[kSize], ri[kSize], rj[kSize];
  double dvpx[kSize], dvpy[kSize], dvpz[kSize];
  double wpix[kSize], wpiy[kSize], wpiz[kSize], wpjx[kSize], wpjy[kSize], wpjz[kSize];
  double dvx[kSize], dvy[kSize], dvz[kSize];
  double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];
  double xix[kSize], xiy[kSize], xiz[kSize];
  Pair pc[kSize];
  // Slots: out.
  double fx[kSize], fy[kSize], fz[kSize], nxtx[kSize], nxty[kSize], nxtz[kSize], ai[kSize], aj[kSize];
};

// The solver for the contact law `Law` (contact.hpp), assembling the tangential part T.
template <typename Law, Tangential T>
class EngineFor final : public LawEngine {
  static constexpr bool kFriction = T != Tangential::kNone;
  static constexpr bool kTorques = T == Tangential::kFull;

 public:
  explicit EngineFor(const ContactParams& c) : law(Law::from(c)) {}

  void start() override {
    rebuild();
    // Forces at t = 0 for the first half kick; no spring increment (no step behind).
    forces(0.0, false, sleep.enabled, false);
  }

  void advance(Tick steps) override {
    const double trigger = 0.25 * skin * skin;  // (skin / 2)^2
    if (!sleep.enabled) {
      if (steps > 0) ++revision;
      for (Tick k = 0; k < steps; ++k) {
        ++step_now;
        if (kick_drift() > trigger) rebuild();
        forces(dt, true, false, false);
      }
      return;
    }
    wake_on_forces();
    const std::size_t n = x.size();
    for (Tick k = 0; k < steps; ++k) {
      ++step_now;
      if (n_asleep == n && n > 0) {
        // Nothing moves: every particle is held, the walls are fixed, and only a change of
        // the external forces (checked above, once per call) can wake one.
        sleep_stats.particle_steps_slept += n;
        ++sleep_stats.steps_all_asleep;
        continue;
      }
      if (n_asleep > 0 && live_dirty) build_live_list();
      if (kick_drift() > trigger) rebuild();
      // The watch (finish) samples every watch_every-th step; the steps that look for
      // particles to put to sleep are among them.
      const bool watch = (since_check + 1) % watch_every == 0;
      if (n_asleep == 0 || 2 * live_list.size() > n) {
        // Most particles live: every row in one pass costs less than the live ones in two.
        // The pair forces are kept for the steps that look for particles to put to sleep
        // (after_step, fall_asleep), which read them and hold them; no other step reads a
        // stored force but a held pair's, which no pass overwrites.
        forces(dt, true, since_check + 1 >= check_every, watch);
      } else {
        pair_forces(dt);
        sum_forces(dt, true, watch);
      }
      after_step();
    }
  }

  double elastic_energy(int threads) const override;
  void save_law(ByteWriter& o) const override { o.put(pc); }
  void load_law(ByteReader& in) override { in.get(pc, pairs.size(), "pair constants"); }

 private:
  Law law;
  std::vector<typename Law::Pair> pc;  // the law's constants of each listed pair

  void rebuild();
  // The contact forces, walls and (kick) the second half kick in one pass (step 3 above);
  // `keep`: the pair forces are stored too (pf; sleeping only); `watch` (sleeping, with
  // kick only): this step's sleeping watch (finish). With some particles asleep
  // (Sleepers), every row but those held whole is walked: held pairs are skipped (held_f), a
  // live sleeping particle's sum is its wake test (as asleep_sum), and (keep) every other
  // pair force is stored.
  void forces(double dt_hist, bool kick, bool keep, bool watch);
  template <bool Sleepers>
  void cross_pair(std::size_t c, double dt_hist);
  template <bool Sleepers>
  void fused_block(std::size_t b, double dt_hist, bool kick, bool watch, bool keep);
  // Some asleep and few live: the pair forces of the live particles stored, then summed per
  // particle.
  void pair_forces(double dt_hist);
  void sum_forces(double dt_hist, bool kick, bool watch);
  // The contact of listed pair p = (i, j) that touches, d = x_i - x_j: the law's force on i,
  // n x F_t and the lever arms (torques -a n x F_t on each).
  struct PairContact {
    ContactForce f;
    Vec3 nxt;
    double ai, aj;
  };
  PairContact contact(std::size_t i, std::uint32_t j, std::uint32_t p, const Vec3& d, double dt_hist);
  // What contact() computes, from the two bodies' values alone (the relative velocities
  // dvp = vp_i - vp_j and dv = v_i - v_j): the one kernel of every pass, scalar or batched.
  static PairContact pair_contact(const Law& law, const typename Law::Pair& pair, const Vec3& d, double ri,
                                  double rj, const Vec3& dvp, const Vec3& wpi, const Vec3& wpj, const Vec3& dv,
                                  const Vec3& wi, const Vec3& wj, Vec3& xi, double dt_hist);
  // The contact kernel over a batch's slots, in one vectorised loop (batched_rows).
  static void batch_kernel(const Law& lw, PairBatch<typename Law::Pair>& bt, std::uint32_t n_b, double dt_hist);
  static void evaluate_batch(const Law& lw, PairBatch<typename Law::Pair>& bt, std::uint32_t n_b, double dt_hist);
  static void evaluate_batch_avx2(const Law& lw, PairBatch<typename Law::Pair>& bt, std::uint32_t n_b,
                                  double dt_hist);
  static void evaluate_batch_avx512(const Law& lw, PairBatch<typename Law::Pair>& bt, std::uint32_t n_b,
                                    double dt_hist);
  // Rows [i0, i1) of a block, whose listed pairs fit in one PairBatch: their touching pairs
  // evaluated as one batch, then each row summed and finished (or, asleep, held).
  template <bool Sleepers, bool Cross>
  void batched_rows(std::uint32_t i0, std::uint32_t i1, std::uint32_t b1, std::uint32_t& next_cross,
                    double dt_hist, bool kick, bool watch, bool keep);
  template <bool Cross, bool Listed>
  void gather_motion(PairBatch<typename Law::Pair>& bt, std::uint32_t first, std::uint32_t n_rows,
                     const std::uint32_t* rows, const std::uint32_t* row_end) const;
  void evaluate(PairBatch<typename Law::Pair>& bt, std::uint32_t n_b, double dt_hist) const;
  // pair_forces over the live rows live_list[k0, k1): as many rows at a time as fit in a
  // PairBatch, evaluated together; a row longer than a batch alone by awake_row or
  // asleep_row.
  void live_rows(std::size_t k0, std::size_t k1, double dt_hist);
  template <typename Also, typename Clear, typename Visit>
  void walk_row(std::size_t i, Also also, Clear clear, Visit visit);
  // One particle's part of pair_forces and sum_forces, awake or asleep (Sleep section).
  void awake_row(std::size_t i, double dt_hist);
  void asleep_row(std::size_t i, double dt_hist);
  void awake_sum(std::size_t i, double dt_hist, bool kick, bool watch);
  void asleep_sum(std::size_t i);
  // The rest of an awake particle's step once its pair forces are summed (f, t): its
  // walls, then (kick) the second half kick and (watch) the sleeping watch.
  void finish(std::size_t i, Vec3 f, Vec3 t, double dt_hist, bool kick, bool watch);
};

}  // namespace

template <typename Law, Tangential T>
void EngineFor<Law, T>::rebuild() {
  // The particles that stay (all, unless some left through an open face) sorted by cell:
  // order[new] = old slot, n_new <= n entries; the per-slot arrays are permuted (and so
  // compacted) by it, and a leaving particle's pairs are dropped with it.
  const std::vector<std::uint32_t> kept = any_open ? remove_leaving() : std::vector<std::uint32_t>{};
  const bool compact = any_open && kept.size() != x.size();
  std::vector<std::uint32_t> order;
  CellGrid grid;
  if (compact) {
    std::vector<Vec3> xk(kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k) xk[k] = x[kept[k]];
    grid = make_grid(xk, 2.0 * r_max + skin, nt);
    order = cell_order(grid, xk, nt);
    for (std::uint32_t& o : order) o = kept[o];
  } else {
    grid = make_grid(x, 2.0 * r_max + skin, nt);
    order = cell_order(grid, x, nt);
  }
  const std::size_t n_old = x.size(), n = order.size();
  std::vector<std::uint32_t> new_slot(n_old, kGone);
  for (std::size_t k = 0; k < n; ++k) new_slot[order[k]] = static_cast<std::uint32_t>(k);

  // fc and tc are not permuted when every particle is awake: a rebuild is always followed
  // by a force evaluation. A sleeping particle keeps its forces, and a pair of sleeping
  // particles its force too.
  // Carry the springs (and held forces) of the old pairs, keyed by the lower new slot
  // (oriented from it).
  const bool held = n_asleep > 0;
  auto carried = [&](std::size_t p) {
    if (new_slot[pairs.first[p]] == kGone || new_slot[pairs.second[p]] == kGone) return false;
    return !(xi[p].x == 0.0 && xi[p].y == 0.0 && xi[p].z == 0.0) ||
           (held && asleep[pairs.first[p]] && asleep[pairs.second[p]]);
  };
  std::vector<std::uint32_t> carry_start(n + 1, 0);
  const std::size_t old_pairs = pairs.size();
  for (std::size_t p = 0; p < old_pairs; ++p) {
    if (!carried(p)) continue;
    const std::uint32_t a = new_slot[pairs.first[p]], b = new_slot[pairs.second[p]];
    ++carry_start[std::min(a, b) + 1];
  }
  for (std::size_t k = 0; k < n; ++k) carry_start[k + 1] += carry_start[k];
  std::vector<std::uint32_t> carry_partner(carry_start[n]);
  std::vector<Vec3> carry_xi(carry_start[n]), carry_pf(held ? carry_start[n] : 0);
  {
    std::vector<std::uint32_t> fill(carry_start.begin(), carry_start.end() - 1);
    for (std::size_t p = 0; p < old_pairs; ++p) {
      if (!carried(p)) continue;
      const std::uint32_t a = new_slot[pairs.first[p]], b = new_slot[pairs.second[p]];
      const std::uint32_t key = std::min(a, b);
      const std::uint32_t at = fill[key]++;
      carry_partner[at] = std::max(a, b);
      carry_xi[at] = a < b ? xi[p] : -xi[p];
      if (held) carry_pf[at] = a < b ? pf[p] : -pf[p];
    }
  }

  permute(id, order, nt);
  permute(x, order, nt);
  permute(v, order, nt);
  permute(w, order, nt);
  permute(vp, order, nt);
  permute(wp, order, nt);
  permute(f_ext, order, nt);
  permute(r, order, nt);
  permute(m, order, nt);
  permute(inv_m, order, nt);
  permute(inv_i, order, nt);
  place_wall_springs(order);
  if (drag) {
    permute(u, order, nt);
    permute(beta, order, nt);
  }
  if (sleep.enabled) {
    permute(quiet, order, nt);
    if (held) {
      permute(asleep, order, nt);
      permute(fc_rest, order, nt);
      permute(ext_rest, order, nt);
      permute(load_limit2, order, nt);
      permute(fw, order, nt);
      permute(fc, order, nt);
      permute(tc, order, nt);
    }
  }
  if (compact) {
    // What is not permuted is recomputed before it is read; it only needs the new length.
    for (auto* a : {&fc, &tc}) a->resize(n);
    for (auto* a : {&asleep, &live, &wake})
      if (!a->empty()) a->resize(n);
    if (sleep.enabled) {
      quiet.resize(n);
      for (auto* a : {&fc_rest, &ext_rest, &fw}) a->resize(n);
      load_limit2.resize(n);
    }
  }
  for (std::size_t k = 0; k < n; ++k) slot[id[k]] = static_cast<std::uint32_t>(k);

  // The reverse index only while some particle sleeps (the passes that read it run only
  // then); fall_asleep builds it when the first fall asleep between two rebuilds.
  build_pairs(grid, x, r, skin, nt, held, pairs);
  const std::size_t np = pairs.size();
  xi.assign(np, Vec3{});
  if (held) {
    // Pairs of two sleeping particles get their held force back below; the others are
    // evaluated before they are read (their first particle is live).
    pf.assign(np, Vec3{});
    if constexpr (kTorques) ptj.assign(np, Vec3{});
  } else if (sleep.enabled) {
    pf.resize(np);
    if constexpr (kTorques) ptj.resize(np);
  }
  pc.resize(np);
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t p = 0; p < np; ++p) {
    const std::uint32_t i = pairs.first[p], j = pairs.second[p];
    pc[p] = law.pair(m[i] * m[j] / (m[i] + m[j]), r[i] * r[j] / (r[i] + r[j]));
    for (std::uint32_t q = carry_start[i]; q < carry_start[i + 1]; ++q)
      if (carry_partner[q] == j) {
        xi[p] = carry_xi[q];
        if (held && asleep[i] && asleep[j]) pf[p] = carry_pf[q];
        break;
      }
  }
  x_build = x;
  ++builds;
  if (compact) ++held_version;
  if (sleep.enabled) held_f.assign(n, Vec3{});
  if (held) {
    // The live list names slots: the passes of this step need it in the new order.
    mark_live();
    build_live_list();
    held_sums();
    ++held_version;
  }
}

// The blocks hold equal work: a particle weighs as its listed pairs and its own step (the
// kicks, about one pair), and as two more if it is near a wall. The split changes no result.
void SolverState::split_blocks() {
  const std::size_t n = x.size(), nb = static_cast<std::size_t>(nt);
  auto weight = [&](std::size_t i) {
    return std::uint64_t{pairs.row_start[i + 1] - pairs.row_start[i]} + 1 + (wall_at[i] != kFar ? 2 : 0);
  };
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < n; ++i) total += weight(i);
  block_start.assign(nb + 1, static_cast<std::uint32_t>(n));
  block_start[0] = 0;
  std::uint64_t sum = 0;
  for (std::size_t i = 0, b = 1; i < n && b < nb; ++i) {
    sum += weight(i);
    while (b < nb && sum * nb >= total * b) block_start[b++] = static_cast<std::uint32_t>(i + 1);
  }
  block_cross.resize(nb);
  crossing.clear();
  for (std::size_t b = 0; b < nb; ++b) {
    block_cross[b] = static_cast<std::uint32_t>(crossing.size());
    const std::uint32_t end = block_start[b + 1];
    for (std::uint32_t p = pairs.row_start[block_start[b]]; p < pairs.row_start[end]; ++p)
      if (pairs.second[p] >= end) crossing.push_back(p);
  }
  cross_f.resize(crossing.size());
  cross_ti.resize(crossing.size());
  cross_tj.resize(crossing.size());
  blocks_for = nt;
  blocks_build = builds;
}

template <typename Law, Tangential T>
void EngineFor<Law, T>::forces(double dt_hist, bool kick, bool keep, bool watch) {
  if (blocks_for != nt || blocks_build != builds) split_blocks();
  keep = keep && !pf.empty();
  const std::size_t nb = block_start.size() - 1, nc = crossing.size();
  auto pass = [&]<bool Sleepers>() {
    if (nb == 1) {
      fused_block<Sleepers>(0, dt_hist, kick, watch, keep);
      return;
    }
#pragma omp parallel num_threads(nt)
    {
#pragma omp for schedule(static)
      for (std::size_t c = 0; c < nc; ++c) cross_pair<Sleepers>(c, dt_hist);
#pragma omp for schedule(static, 1)
      for (std::size_t b = 0; b < nb; ++b) fused_block<Sleepers>(b, dt_hist, kick, watch, keep);
    }
  };
  if (n_asleep == 0) pass.template operator()<false>();
  else pass.template operator()<true>();
}

// A pair whose second particle lies in a later block: evaluated before the blocks, as the
// fused pass would (both particles before their kick).
template <typename Law, Tangential T>
template <bool Sleepers>
inline void EngineFor<Law, T>::cross_pair(std::size_t c, double dt_hist) {
  const std::uint32_t p = crossing[c], i = pairs.first[p], j = pairs.second[p];
  if constexpr (Sleepers) {
    if (asleep[i] && asleep[j]) {  // held: in both particles' held_f, no torque
      cross_f[c] = cross_ti[c] = cross_tj[c] = Vec3{};
      return;
    }
  }
  const bool touch = touching(p);
  if constexpr (kFriction) xi[p] *= touch ? 1.0 : 0.0;
  if (!touch) {
    cross_f[c] = cross_ti[c] = cross_tj[c] = Vec3{};
    return;
  }
  const PairContact k = contact(i, j, p, x[i] - x[j], dt_hist);
  cross_f[c] = k.f.total;
  if constexpr (kTorques) {
    cross_ti[c] = k.ai * k.nxt;
    cross_tj[c] = k.aj * k.nxt;
  }
}

// Block b of the fused pass. Its particles' sums start with the cross pairs they are second
// in (by pair index); then each row in turn: i adds its pairs in order (the cross ones as
// evaluated, the others evaluated now and taken off j's sum), so that i's sum is whole
// when its row is done (every pair (k, i) has k < i), and finish() adds its walls and
// kicks it. No later row reads i, and no earlier one is left to read it.
// With Sleepers: a sleeping particle's torque is held (not summed, tc kept), a pair of two
// sleeping ones is skipped (held_f has its force), a sleeping particle ends with its wake
// test, and one that is not live (every partner asleep) is skipped, its force held too.
template <typename Law, Tangential T>
template <bool Sleepers>
void EngineFor<Law, T>::fused_block(std::size_t b, double dt_hist, bool kick, bool watch, bool keep) {
  auto held = [&](std::uint32_t i) { return Sleepers && asleep[i]; };
  auto whole = [&](std::uint32_t i) { return Sleepers && held_whole(i); };
  const std::uint32_t b0 = block_start[b], b1 = block_start[b + 1];
  for (std::uint32_t i = b0; i < b1; ++i) {
    if (!whole(i)) fc[i] = Vec3{};
    if (!held(i)) tc[i] = Vec3{};
  }
  const std::size_t nc = crossing.size();
  for (std::size_t c = 0; c < nc; ++c) {
    const std::uint32_t j = pairs.second[crossing[c]];
    if (j < b0 || j >= b1) continue;
    fc[j] -= cross_f[c];
    if constexpr (kTorques) {
      if (!held(j)) tc[j] -= cross_tj[c];
    }
  }
  std::uint32_t next_cross = block_cross[b];
  for (std::uint32_t i = b0; i < b1; ++i) {
    {
      // The rows from i whose listed pairs fit in a batch (and as many rows at most); a row
      // longer than a batch alone is walked as below.
      constexpr std::uint32_t kSize = PairBatch<typename Law::Pair>::kSize;
      std::uint32_t i1 = i;
      while (i1 < b1 && i1 - i < kSize && pairs.row_start[i1 + 1] - pairs.row_start[i] <= kSize) ++i1;
      if (i1 > i) {
        // Cross pairs among these rows' pairs (crossing is ascending)?
        if (next_cross < crossing.size() && crossing[next_cross] < pairs.row_start[i1])
          batched_rows<Sleepers, true>(i, i1, b1, next_cross, dt_hist, kick, watch, keep);
        else
          batched_rows<Sleepers, false>(i, i1, b1, next_cross, dt_hist, kick, watch, keep);
        i = i1 - 1;
        continue;
      }
    }
    if (whole(i)) continue;
    const Vec3 x_i = x[i];
    const bool held_i = held(i);
    Vec3 f = fc[i], t = tc[i];
    walk_row(
        i, [&](std::uint32_t j) { return j >= b1; },
        [&](std::uint32_t p) {
          if (keep && !(held_i && asleep[pairs.second[p]])) pf[p] = Vec3{};
        },
        [&](std::uint32_t p, std::uint32_t j) {
          if (j >= b1) {  // a cross pair: its force as evaluated, in its place
            const std::uint32_t c = next_cross++;
            f += cross_f[c];
            if constexpr (kTorques) t -= cross_ti[c];
            if (keep && !(held_i && asleep[j])) pf[p] = cross_f[c];
            return;
          }
          if (held_i && asleep[j]) return;  // held (held_f)
          const PairContact c = contact(i, j, p, x_i - x[j], dt_hist);
          f += c.f.total;
          fc[j] -= c.f.total;
          if constexpr (kTorques) {
            t -= c.ai * c.nxt;
            if (!held(j)) tc[j] -= c.aj * c.nxt;
          }
          if (keep) pf[p] = c.f.total;
        });
    if (held_i) {
      hold(i, f);
      continue;
    }
    finish(i, f, t, dt_hist, kick, watch);
  }
}

// The contact kernel over the slots of a batch (batched_rows): one loop, vectorised.
template <typename Law, Tangential T>
[[gnu::always_inline]] inline void EngineFor<Law, T>::batch_kernel(const Law& lw, PairBatch<typename Law::Pair>& bt,
                                                                   std::uint32_t n_b, double dt_hist) {
  for (std::uint32_t k = 0; k < n_b; ++k) {
    Vec3 xk{bt.xix[k], bt.xiy[k], bt.xiz[k]};
    const PairContact c = pair_contact(
        lw, bt.pc[k], Vec3{bt.dx[k], bt.dy[k], bt.dz[k]}, bt.ri[k], bt.rj[k],
        Vec3{bt.dvpx[k], bt.dvpy[k], bt.dvpz[k]}, Vec3{bt.wpix[k], bt.wpiy[k], bt.wpiz[k]},
        Vec3{bt.wpjx[k], bt.wpjy[k], bt.wpjz[k]}, Vec3{bt.dvx[k], bt.dvy[k], bt.dvz[k]},
        Vec3{bt.wix[k], bt.wiy[k], bt.wiz[k]}, Vec3{bt.wjx[k], bt.wjy[k], bt.wjz[k]}, xk, dt_hist);
    bt.fx[k] = c.f.total.x, bt.fy[k] = c.f.total.y, bt.fz[k] = c.f.total.z;
    if constexpr (kTorques) {
      bt.nxtx[k] = c.nxt.x, bt.nxty[k] = c.nxt.y, bt.nxtz[k] = c.nxt.z;
      bt.ai[k] = c.ai, bt.aj[k] = c.aj;
    }
    if constexpr (kFriction) bt.xix[k] = xk.x, bt.xiy[k] = xk.y, bt.xiz[k] = xk.z;
  }
}
template <typename Law, Tangential T>
void EngineFor<Law, T>::evaluate_batch(const Law& lw, PairBatch<typename Law::Pair>& bt, std::uint32_t n_b,
                                       double dt_hist) {
  batch_kernel(lw, bt, n_b, dt_hist);
}
template <typename Law, Tangential T>
[[gnu::target("avx2")]] void EngineFor<Law, T>::evaluate_batch_avx2(const Law& lw, PairBatch<typename Law::Pair>& bt,
                                                                      std::uint32_t n_b, double dt_hist) {
  batch_kernel(lw, bt, n_b, dt_hist);
}
template <typename Law, Tangential T>
[[gnu::target("avx512f,prefer-vector-width=512")]] void EngineFor<Law, T>::evaluate_batch_avx512(
    const Law& lw, PairBatch<typename Law::Pair>& bt, std::uint32_t n_b, double dt_hist) {
  batch_kernel(lw, bt, n_b, dt_hist);
}

// The motion of a batch's slots (relative velocities, spins, springs, the pair constants),
// gathered row by row after their geometry: the n_rows rows from `first` (or, Listed, the
// rows rows[0, n_rows)), whose entries end at row_end[k] for the k-th.
template <typename Law, Tangential T>
template <bool Cross, bool Listed>
[[gnu::always_inline]] inline void EngineFor<Law, T>::gather_motion(PairBatch<typename Law::Pair>& bt,
                                                                    std::uint32_t first, std::uint32_t n_rows,
                                                                    const std::uint32_t* rows,
                                                                    const std::uint32_t* row_end) const {
  using Batch = PairBatch<typename Law::Pair>;
  const Vec3* const vps = vp.data();
  const Vec3* const wps = wp.data();
  const Vec3* const vs = v.data();
  const Vec3* const ws = w.data();
  const Vec3* const xis = xi.data();
  const typename Law::Pair* const pcs = pc.data();
  std::uint32_t e = 0;
  auto row = [&](std::uint32_t i, std::uint32_t e1) [[gnu::always_inline]] {
    if (e == e1) return;
    const Vec3 vp_i = vps[i], wp_i = wps[i], v_i = vs[i], w_i = ws[i];
    for (; e < e1; ++e) {
      const std::uint32_t k = Cross ? bt.slot[e] : e;
      if (Cross && k == Batch::kCross) continue;
      const std::uint32_t j = bt.second[e], p = bt.pair[e];
      const Vec3 dvp = vp_i - vps[j];
      bt.dvpx[k] = dvp.x, bt.dvpy[k] = dvp.y, bt.dvpz[k] = dvp.z;
      bt.wpix[k] = wp_i.x, bt.wpiy[k] = wp_i.y, bt.wpiz[k] = wp_i.z;
      const Vec3 wp_j = wps[j];
      bt.wpjx[k] = wp_j.x, bt.wpjy[k] = wp_j.y, bt.wpjz[k] = wp_j.z;
      bt.pc[k] = pcs[p];
      if constexpr (kFriction) {
        const Vec3 dv = v_i - vs[j], w_j = ws[j], xp = xis[p];
        bt.dvx[k] = dv.x, bt.dvy[k] = dv.y, bt.dvz[k] = dv.z;
        bt.wix[k] = w_i.x, bt.wiy[k] = w_i.y, bt.wiz[k] = w_i.z;
        bt.wjx[k] = w_j.x, bt.wjy[k] = w_j.y, bt.wjz[k] = w_j.z;
        bt.xix[k] = xp.x, bt.xiy[k] = xp.y, bt.xiz[k] = xp.z;
      }
    }
  };
  if constexpr (Listed)
    for (std::uint32_t q = 0; q < n_rows; ++q) row(rows[q], row_end[q]);
  else
    for (std::uint32_t i = first; i < first + n_rows; ++i) row(i, row_end[i - first]);
}

// The batch's n_b slots through the contact kernel: eight contacts at once where the
// processor has AVX-512, four where it has AVX2, else the two of SSE2 (without FMA, so the
// results are the same bits at every width).
template <typename Law, Tangential T>
[[gnu::always_inline]] inline void EngineFor<Law, T>::evaluate(PairBatch<typename Law::Pair>& bt, std::uint32_t n_b,
                                                               double dt_hist) const {
  static const int width = __builtin_cpu_supports("avx512f") ? 8 : __builtin_cpu_supports("avx2") ? 4 : 2;
  if (width == 8) evaluate_batch_avx512(law, bt, n_b, dt_hist);
  else if (width == 4) evaluate_batch_avx2(law, bt, n_b, dt_hist);
  else evaluate_batch(law, bt, n_b, dt_hist);
}

// Rows [i0, i1) of a block, as fused_block walks them one by one, with the same operations
// in the same order: first every listed pair of the rows is tested (walk_row's first
// pass), then the touching ones are gathered and evaluated together,
// then each row in turn sums its pairs in order and is finished. Evaluating the rows'
// contacts before any of them is kicked changes nothing: a pair (i, j) has j > i, and j
// is kicked after i's row. Cross: some listed pair of the rows crosses into a later block
// (only the last rows of a block, with several threads); without, every entry is a slot.
// The arrays are read through local pointers and the bounds kept in locals: the batch's
// stores of indices could otherwise alias the pair list, which the compiler then reloads.
template <typename Law, Tangential T>
template <bool Sleepers, bool Cross>
void EngineFor<Law, T>::batched_rows(std::uint32_t i0, std::uint32_t i1, std::uint32_t b1,
                                     std::uint32_t& next_cross, double dt_hist, bool kick, bool watch,
                                     bool keep) {
  using Batch = PairBatch<typename Law::Pair>;
  Batch bt;
  const std::uint32_t* const row = pairs.row_start.data();
  const std::uint32_t* const second = pairs.second.data();
  const Vec3* const xs = x.data();
  const double* const rs_of = r.data();
  Vec3* const xis = xi.data();
  std::uint32_t row_end[Batch::kSize];  // entries of rows i0..i end at row_end[i - i0]
  std::uint32_t n_e = 0, n_b = 0;       // entries, slots (the same without Cross)
  for (std::uint32_t i = i0; i < i1; ++i) {
    const std::uint32_t p0 = row[i], p1 = row[i + 1];
    if (Sleepers && held_whole(i)) {
      // Every pair held (held_f): only its cross pairs are entries, so that next_cross
      // stays in step.
      if constexpr (Cross)
        for (std::uint32_t p = p0; p < p1; ++p) {
          bt.pair[n_e] = p;
          bt.second[n_e] = second[p];
          bt.slot[n_e] = Batch::kCross;
          n_e += static_cast<std::uint32_t>(second[p] >= b1);
        }
      row_end[i - i0] = Cross ? n_e : n_b;
      continue;
    }
    const Vec3 x_i = xs[i];
    const double ri = rs_of[i];
    const bool held_i = Sleepers && asleep[i];
    for (std::uint32_t p = p0; p < p1; ++p) {
      const std::uint32_t j = second[p];
      const Vec3 d = x_i - xs[j];
      const double rj = rs_of[j], rs = ri + rj;
      const bool touch = dot(d, d) < rs * rs, crossing_pair = Cross && j >= b1;
      const bool held_pair = held_i && asleep[j];
      const std::uint32_t at = Cross ? n_e : n_b;
      bt.pair[at] = p;
      bt.second[at] = j;
      if constexpr (Cross) bt.slot[at] = crossing_pair ? Batch::kCross : n_b;
      // The geometry of the next slot, kept if this pair is it (overwritten if not).
      bt.dx[n_b] = d.x, bt.dy[n_b] = d.y, bt.dz[n_b] = d.z;
      bt.ri[n_b] = ri, bt.rj[n_b] = rj;
      // Without a branch: whether a listed pair touches is a coin toss in a packed bed. A
      // held pair is no entry (held_f has its force) unless it crosses.
      if constexpr (Cross) n_e += static_cast<std::uint32_t>((touch & !held_pair) | crossing_pair);
      n_b += static_cast<std::uint32_t>(touch & !crossing_pair & !held_pair);
      // A spring of a pair apart is cleared; without sleepers or cross pairs, every spring
      // of the rows is cleared at once below, and those in contact written back.
      if constexpr (kFriction && (Sleepers || Cross)) xis[p] *= static_cast<double>(touch);
    }
    row_end[i - i0] = Cross ? n_e : n_b;
    if (keep)
      for (std::uint32_t p = p0; p < p1; ++p)
        if (!(held_i && asleep[second[p]])) pf[p] = Vec3{};
  }
  gather_motion<Cross, false>(bt, i0, i1 - i0, nullptr, row_end);
  if constexpr (kFriction && !Sleepers && !Cross)
    std::fill(xis + row[i0], xis + row[i1], Vec3{});  // the springs in contact now in the batch
  evaluate(bt, n_b, dt_hist);
  Vec3* const fcs = fc.data();
  Vec3* const tcs = tc.data();
  std::uint32_t e = 0;
  for (std::uint32_t i = i0; i < i1; ++i) {
    Vec3 f = fcs[i], t = tcs[i];
    const std::uint32_t e1 = row_end[i - i0];
    for (; e < e1; ++e) {
      const std::uint32_t k = Cross ? bt.slot[e] : e, p = bt.pair[e], j = bt.second[e];
      if (Cross && k == Batch::kCross) {  // its force as evaluated, in its place (0 if held)
        const std::uint32_t c = next_cross++;
        f += cross_f[c];
        if constexpr (kTorques) t -= cross_ti[c];
        if (keep && !(Sleepers && asleep[i] && asleep[j])) pf[p] = cross_f[c];
        continue;
      }
      const Vec3 fk{bt.fx[k], bt.fy[k], bt.fz[k]};
      f += fk;
      fcs[j] -= fk;
      if constexpr (kTorques) {
        const Vec3 nxt{bt.nxtx[k], bt.nxty[k], bt.nxtz[k]};
        t -= bt.ai[k] * nxt;
        if (!(Sleepers && asleep[j])) tcs[j] -= bt.aj[k] * nxt;
      }
      if constexpr (kFriction) xis[p] = Vec3{bt.xix[k], bt.xiy[k], bt.xiz[k]};
      if (keep) pf[p] = fk;
    }
    if (Sleepers && asleep[i]) {  // held: its sum is its wake test (if live)
      if (live[i]) hold(i, f);
      continue;
    }
    finish(i, f, t, dt_hist, kick, watch);
  }
}

// Each live row's results (pf, ptj and xi of its own pairs, fc and tc of it) are its own,
// so the rows may go in any grouping: the chunks of the live list and their batches change
// no bit.
template <typename Law, Tangential T>
void EngineFor<Law, T>::pair_forces(double dt_hist) {
  constexpr std::size_t kChunk = 256;  // live rows per task
  const std::size_t nl = live_list.size(), chunks = (nl + kChunk - 1) / kChunk;
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t c = 0; c < chunks; ++c) live_rows(c * kChunk, std::min(nl, (c + 1) * kChunk), dt_hist);
}

// As awake_row and asleep_row, row by row, with the same operations: every listed pair of
// an awake row is tested (its spring cleared if apart), and of a sleeping row those with an
// awake partner (the others are held); the touching ones are evaluated together; then each
// row sums its pairs in order and stores them (pf, ptj).
template <typename Law, Tangential T>
void EngineFor<Law, T>::live_rows(std::size_t k0, std::size_t k1, double dt_hist) {
  using Batch = PairBatch<typename Law::Pair>;
  Batch bt;
  const std::uint32_t* const row = pairs.row_start.data();
  const std::uint32_t* const second = pairs.second.data();
  const std::uint32_t* const rows = live_list.data();
  const Vec3* const xs = x.data();
  const double* const rs_of = r.data();
  Vec3* const xis = xi.data();
  Vec3* const pfs = pf.data();
  Vec3* const ptjs = ptj.data();
  std::uint32_t row_end[Batch::kSize];
  std::size_t k = k0;
  while (k < k1) {
    const std::uint32_t first = rows[k];
    if (row[first + 1] - row[first] > Batch::kSize) {
      if (asleep[first]) asleep_row(first, dt_hist);
      else awake_row(first, dt_hist);
      ++k;
      continue;
    }
    // The rows from k whose listed pairs fit in the batch together.
    std::uint32_t n_rows = 0, listed = 0, n_b = 0;
    for (; k + n_rows < k1 && n_rows < Batch::kSize; ++n_rows) {
      const std::uint32_t i = rows[k + n_rows], p0 = row[i], p1 = row[i + 1];
      if (listed + (p1 - p0) > Batch::kSize) break;
      listed += p1 - p0;
      const Vec3 x_i = xs[i];
      const double ri = rs_of[i];
      const bool held_i = asleep[i] != 0;
      for (std::uint32_t p = p0; p < p1; ++p) {
        const std::uint32_t j = second[p];
        if (held_i && asleep[j]) continue;  // held (held_f)
        const Vec3 d = x_i - xs[j];
        const double rj = rs_of[j], rs = ri + rj;
        const bool touch = dot(d, d) < rs * rs;
        pfs[p] = Vec3{};
        if constexpr (kTorques) ptjs[p] = Vec3{};
        if constexpr (kFriction) {
          if (held_i) xis[p] = touch ? xis[p] : Vec3{};
          else xis[p] *= static_cast<double>(touch);
        }
        bt.pair[n_b] = p;
        bt.second[n_b] = j;
        bt.dx[n_b] = d.x, bt.dy[n_b] = d.y, bt.dz[n_b] = d.z;
        bt.ri[n_b] = ri, bt.rj[n_b] = rj;
        n_b += static_cast<std::uint32_t>(touch);
      }
      row_end[n_rows] = n_b;
    }
    gather_motion<false, true>(bt, 0, n_rows, rows + k, row_end);
    evaluate(bt, n_b, dt_hist);
    std::uint32_t e = 0;
    for (std::uint32_t q = 0; q < n_rows; ++q) {
      const std::uint32_t i = rows[k + q], e1 = row_end[q];
      Vec3 fi{}, ti{};
      for (; e < e1; ++e) {
        const std::uint32_t p = bt.pair[e];
        const Vec3 fk{bt.fx[e], bt.fy[e], bt.fz[e]};
        fi += fk;
        pfs[p] = fk;
        if constexpr (kTorques) {
          const Vec3 nxt{bt.nxtx[e], bt.nxty[e], bt.nxtz[e]};
          ti -= bt.ai[e] * nxt;
          ptjs[p] = -bt.aj[e] * nxt;
        }
        if constexpr (kFriction) xis[p] = Vec3{bt.xix[e], bt.xiy[e], bt.xiz[e]};
      }
      fc[i] = fi;
      if (!asleep[i]) tc[i] = ti;
    }
    k += n_rows;
  }
}

template <typename Law, Tangential T>
inline typename EngineFor<Law, T>::PairContact EngineFor<Law, T>::contact(
    std::size_t i, std::uint32_t j, std::uint32_t p, const Vec3& d, double dt_hist) {
  return pair_contact(law, pc[p], d, r[i], r[j], vp[i] - vp[j], wp[i], wp[j], v[i] - v[j], w[i], w[j], xi[p],
                      dt_hist);
}

template <typename Law, Tangential T>
[[gnu::always_inline]] inline typename EngineFor<Law, T>::PairContact EngineFor<Law, T>::pair_contact(
    const Law& law, const typename Law::Pair& pair, const Vec3& d, double ri, double rj, const Vec3& dvp,
    const Vec3& wpi, const Vec3& wpj, const Vec3& dv, const Vec3& wi, const Vec3& wj, Vec3& xi, double dt_hist) {
  const double rs = ri + rj;
  const double dist = std::sqrt(dot(d, d));
  const Vec3 nv = d * (1.0 / dist);
  const double hd = 0.5 * (rs - dist);
  // Contact point mid-overlap: lever arms r - delta/2 add up to the centre distance, so
  // pair torques conserve angular momentum exactly.
  const double ai = ri - hd, aj = rj - hd;
  const Vec3 v_rel = dvp - cross(ai * wpi + aj * wpj, nv);
  if constexpr (kFriction) {
    const Vec3 v_mid = dv - cross(ai * wi + aj * wj, nv);
    const ContactForce f = law.force(pair, nv, 2.0 * hd, v_rel, v_mid, xi, dt_hist);
    // Torques -(r - delta/2) n x F_t on both (sign: walls.hpp).
    return {f, cross(nv, f.tangential), ai, aj};
  } else {
    return {law.frictionless_force(pair, nv, 2.0 * hd, v_rel), Vec3{}, ai, aj};
  }
}

// Walks the listed pairs of row i in order: pass 1, branch-free, picks those that touch or
// for whose partner j `also(j)` holds, clears the spring of those apart and calls
// clear(p) on every pair; pass 2 calls visit(p, j) on the picked ones. Most rows hold
// fewer than 16 pairs; longer ones go in pieces. Clearing every listed pair avoids an
// unpredictable branch per pair.
template <typename Law, Tangential T>
template <typename Also, typename Clear, typename Visit>
inline void EngineFor<Law, T>::walk_row(std::size_t i, Also also, Clear clear, Visit visit) {
  const std::uint32_t* row = pairs.row_start.data();
  const std::uint32_t* second = pairs.second.data();
  const Vec3 x_i = x[i];
  const double ri = r[i];
  std::uint32_t picked[16];
  for (std::uint32_t from = row[i]; from < row[i + 1]; from += 16) {
    const std::uint32_t to = std::min<std::uint32_t>(row[i + 1], from + 16);
    unsigned count = 0;
    for (std::uint32_t p = from; p < to; ++p) {
      const std::uint32_t j = second[p];
      const Vec3 d = x_i - x[j];
      const double rs = ri + r[j];
      const bool touch = dot(d, d) < rs * rs;
      picked[count] = p;
      count += static_cast<unsigned>(touch | also(j));  // no branch (batched_rows)
      if constexpr (kFriction) xi[p] *= static_cast<double>(touch);
      clear(p);
    }
    for (unsigned k = 0; k < count; ++k) visit(picked[k], second[picked[k]]);
  }
}

template <typename Law, Tangential T>
inline void EngineFor<Law, T>::awake_row(std::size_t i, double dt_hist) {
  const Vec3 x_i = x[i];
  Vec3 fi{}, ti{};
  walk_row(
      i, [](std::uint32_t) { return false; },
      [&](std::uint32_t p) {
        pf[p] = Vec3{};
        if constexpr (kTorques) ptj[p] = Vec3{};
      },
      [&](std::uint32_t p, std::uint32_t j) {
        const PairContact c = contact(i, j, p, x_i - x[j], dt_hist);
        fi += c.f.total;
        pf[p] = c.f.total;
        if constexpr (kTorques) {
          ti -= c.ai * c.nxt;
          ptj[p] = -c.aj * c.nxt;
        }
      });
  fc[i] = fi;
  tc[i] = ti;
}

// A sleeping particle's own pairs: those with a sleeping partner are held (force and
// spring as they were); those with an awake partner are evaluated as usual (i at rest), so
// the partner feels i as a fixed body and i's force shows the change. i's torque is held.
template <typename Law, Tangential T>
inline void EngineFor<Law, T>::asleep_row(std::size_t i, double dt_hist) {
  const Vec3 x_i = x[i];
  const double ri = r[i];
  Vec3 fi{};
  for (std::uint32_t p = pairs.row_start[i]; p < pairs.row_start[i + 1]; ++p) {
    const std::uint32_t j = pairs.second[p];
    if (asleep[j]) continue;  // held (held_f)
    const Vec3 d = x_i - x[j];
    const double rs = ri + r[j];
    pf[p] = Vec3{};
    if constexpr (kTorques) ptj[p] = Vec3{};
    if (!(dot(d, d) < rs * rs)) {
      xi[p] = Vec3{};
      continue;
    }
    const PairContact c = contact(i, j, p, d, dt_hist);
    fi += c.f.total;
    pf[p] = c.f.total;
    if constexpr (kTorques) ptj[p] = -c.aj * c.nxt;
  }
  fc[i] = fi;
}

template <typename Law, Tangential T>
void EngineFor<Law, T>::sum_forces(double dt_hist, bool kick, bool watch) {
  const std::size_t nl = live_list.size();
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t k = 0; k < nl; ++k) {
    const std::uint32_t i = live_list[k];
    if (asleep[i]) asleep_sum(i);
    else awake_sum(i, dt_hist, kick, watch);
  }
}

template <typename Law, Tangential T>
inline void EngineFor<Law, T>::awake_sum(std::size_t i, double dt_hist, bool kick, bool watch) {
  Vec3 f = fc[i], t = tc[i];  // i's own pairs (pair_forces)
  for (std::uint32_t k = pairs.rev_start[i]; k < pairs.rev_start[i + 1]; ++k) {
    const std::uint32_t p = pairs.rev_pair[k];
    f -= pf[p];
    if constexpr (kTorques) t += ptj[p];
  }
  finish(i, f, t, dt_hist, kick, watch);
}

template <typename Law, Tangential T>
[[gnu::always_inline]] inline void EngineFor<Law, T>::finish(std::size_t i, Vec3 f, Vec3 t, double dt_hist, bool kick, bool watch) {
  const double h = 0.5 * dt;
  const Vec3 f_pairs = f;
  if (wall_at[i] != kFar)
    add_wall_forces<T>(law, walls, x[i], vp[i], wp[i], v[i], w[i], r[i], m[i], wall_xi[wall_at[i]].axis, dt_hist,
                       f, t);
  fc[i] = f;
  tc[i] = t;
  if (!kick) return;
  const Vec3 a = (f + f_ext[i]) * inv_m[i] + g;
  if (drag) {
    const double bh = h * beta[i] * inv_m[i];
    v[i] = (v[i] + h * a + bh * u[i]) * (1.0 / (1.0 + bh));
  } else {
    v[i] += h * a;
  }
  w[i] += (h * inv_i[i]) * t;
  if (watch) {
    // Quiescent: slow, and the net force small against the weight (Sleep). The wall force
    // is kept for a particle still at this step, the only kind that can fall asleep after
    // it (fall_asleep; fw is read for sleeping particles only).
    const Vec3 a_net = drag ? a + (beta[i] * inv_m[i]) * (u[i] - v[i]) : a;
    const double r2 = r[i] * r[i];
    bool still = dot(v[i], v[i]) < speed2 && dot(a_net, a_net) < accel2;
    if (still && dot(w[i], w[i]) * r2 >= speed2) {
      // Spinning too fast, unless it touches no other particle (no pair force) and one
      // wall: a spin about the wall's normal moves no contact point, and nothing in the law
      // damps it (no twisting resistance), so a rattler spinning on the floor would stay
      // awake for ever. That spin is not counted. (Looked at only for the grains that are
      // otherwise still: the walls are not tested again for every grain of a moving bed.)
      double spin2 = dot(w[i], w[i]);
      if (f_pairs.x == 0.0 && f_pairs.y == 0.0 && f_pairs.z == 0.0) {
        int touched = 0, axis = 0;
        for (int k = 0; k < 3; ++k) {
          double delta = 0.0, sign = 0.0;
          if (walls.touch(k, x[i], r[i], delta, sign)) {
            ++touched;
            axis = k;
          }
        }
        if (touched == 1) spin2 -= w[i][axis] * w[i][axis];
      }
      still = spin2 * r2 < speed2;
    }
    if (still) fw[i] = f - f_pairs;
    quiet[i] = still ? std::min(quiet[i] + watch_every, sleep_window) : 0u;
  }
}

// A sleeping particle's force now: its pairs with awake partners as evaluated, its held
// pairs (held_f) and its held wall force. It is marked to wake when that, with the
// external force, has moved from the one it fell asleep under by more than the tolerance.
template <typename Law, Tangential T>
inline void EngineFor<Law, T>::asleep_sum(std::size_t i) {
  Vec3 f = fc[i];
  for (std::uint32_t k = pairs.rev_start[i]; k < pairs.rev_start[i + 1]; ++k) {
    const std::uint32_t p = pairs.rev_pair[k];
    if (!asleep[pairs.first[p]]) f -= pf[p];
  }
  hold(i, f);
}

template <typename Law, Tangential T>
double EngineFor<Law, T>::elastic_energy(int threads) const {
  const std::size_t n = x.size(), np = pairs.size();
  double e = ordered_sum(np, threads, [&](std::size_t p) {
    const double delta = overlap(p);
    if (!(delta > 0.0)) return 0.0;
    return law.elastic_energy(pc[p], delta, xi[p]);
  });
  e += ordered_sum(n, threads, [&](std::size_t i) {
    double ei = 0.0;
    if (wall_at[i] == kFar) return ei;
    for (int a = 0; a < 3; ++a) {
      double delta = 0.0, sign = 0.0;
      if (walls.touch(a, x[i], r[i], delta, sign))
        ei += law.elastic_energy(law.pair(m[i], r[i]), delta, wall_xi[wall_at[i]].axis[a]);
    }
    return ei;
  });
  return e;
}

// Checkpoints. The image holds every member that a later step reads; what the constructor
// derives from Params (walls, gravity, dt, skin, the sleep thresholds) is not in it, so the
// Solver restored must be built from the same Params and particles.
template <typename IO, typename S>
void SolverState::image(IO& io, S& s) {
  io.item(s.gone);
  const std::size_t n_all = s.slot.size();
  if (s.gone.size() > n_all) throw RunError("the DEM checkpoint removes more particles than there are");
  const std::size_t n = n_all - s.gone.size(), ns = s.sleep.enabled ? n : 0;
  io.item(s.builds, s.r_max, s.drag);
  io.sized(n, "particle order", s.id);
  io.sized(n_all, "particle slots", s.slot);
  io.sized(n, "particle vectors", s.x, s.v, s.w, s.fc, s.tc, s.f_ext, s.x_build, s.vp, s.wp);
  io.sized(n, "particle scalars", s.r, s.m, s.inv_m, s.inv_i);
  io.sized(n, "wall spring entries", s.wall_at);
  io.item(s.wall_xi);
  io.item(s.u, s.beta);  // the drag's (empty without it)
  io.item(s.since_check);
  io.sized(ns, "sleep flags", s.asleep, s.live, s.wake, s.quiet);
  io.item(s.live_list, s.marked, s.live_dirty);
  io.sized(ns, "sleep forces", s.fc_rest, s.ext_rest, s.fw, s.load_limit2);
  io.item(s.n_asleep, s.sleep_stats, s.revision, s.held_version);
  io.item(s.pairs.first);
  io.sized(s.pairs.first.size(), "pair list", s.pairs.second, s.xi);
  io.item(s.pairs.row_start, s.pairs.rev_start, s.pairs.rev_pair, s.pf, s.ptj);
}

void SolverState::save(ByteWriter& o) const { image(o, *this); }

void SolverState::load(ByteReader& in) {
  image(in, *this);
  const std::size_t n = id.size();
  if (sleep.enabled) held_f.assign(n, Vec3{});
  held_cached = diag_cached = ~std::uint64_t{0};
  blocks_for = 0;
  if (drag && (beta.size() != n || u.size() != n)) throw RunError(in.what() + ": drag arrays of the wrong size");
  // Every index the passes follow must stay in range: a damaged image is refused here.
  auto below = [&](const std::vector<std::uint32_t>& a, std::size_t limit) {
    for (std::uint32_t k : a)
      if (k >= limit) throw RunError(in.what() + ": an index past its array");
  };
  const std::size_t n_all = slot.size();
  below(id, n_all);
  for (std::uint32_t k : slot)
    if (k != kGone && k >= n) throw RunError(in.what() + ": an index past its array");
  for (const Removal& left : gone)
    if (left.id >= n_all || slot[left.id] != kGone) throw RunError(in.what() + ": a removed particle still in the box");
  below(pairs.first, n);
  below(pairs.second, n);
  for (std::uint32_t k : wall_at)
    if (k != kFar && k >= wall_xi.size()) throw RunError(in.what() + ": an index past its array");
  below(pairs.rev_pair, pairs.size());
  below(live_list, n);
  below(marked, n);
  // The reverse index is built with sleeping only, and is there while some particle sleeps.
  const bool reverse = !pairs.rev_start.empty();
  if ((reverse && !sleep.enabled) || (n_asleep > 0 && !reverse) || pairs.row_start.size() != n + 1 ||
      (reverse && pairs.rev_start.size() != n + 1) ||
      (n > 0 && (pairs.row_start[n] != pairs.size() ||
                 (reverse && (pairs.rev_start[n] != pairs.rev_pair.size() || pairs.rev_pair.size() != pairs.size())))) ||
      (!reverse && !pairs.rev_pair.empty()) ||
      !(ptj.empty() || ptj.size() == pairs.size()) || !(pf.empty() || pf.size() == pairs.size()) ||
      (sleep.enabled && pf.size() != pairs.size()))
    throw RunError(in.what() + ": a pair list of another layout");
  if (n_asleep > 0) held_sums();  // derived, so not in the image
}

void SolverState::place_wall_springs(const std::vector<std::uint32_t>& order) {
  const std::size_t n = order.size();
  std::vector<std::uint32_t> at(n, kFar);
  std::vector<WallSprings> springs;
  for (std::size_t k = 0; k < n; ++k) {
    if (!walls.near(x[k], r[k] + skin)) continue;
    at[k] = static_cast<std::uint32_t>(springs.size());
    const std::uint32_t old = wall_at.empty() ? kFar : wall_at[order[k]];
    springs.push_back(old != kFar ? wall_xi[old] : WallSprings{});
  }
  wall_at.swap(at);
  wall_xi.swap(springs);
}

void SolverState::held_sums() {
  const std::size_t n = x.size();
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t i = 0; i < n; ++i) held_sum(i);
}

double SolverState::kick_drift() {
  // One loop per case (drag or not, open faces or not), the particle's step inline in it: a
  // call per particle cost more than the step.
  auto pass = [&]<bool Drag, bool Open>() {
    const double h = 0.5 * dt;
    // The values in locals: the arrays could alias, and the compiler would reload them.
    auto move = [&](std::size_t i) [[gnu::always_inline]] {
      Vec3 a = (fc[i] + f_ext[i]) * inv_m[i] + g;
      if constexpr (Drag) a += (beta[i] * inv_m[i]) * (u[i] - v[i]);
      const Vec3 kick_w = (h * inv_i[i]) * tc[i];
      const Vec3 v_i = v[i] + h * a, w_i = w[i] + kick_w, x_i = x[i] + dt * v_i;
      v[i] = v_i;
      w[i] = w_i;
      x[i] = x_i;
      vp[i] = v_i + h * a;
      wp[i] = w_i + kick_w;
      const Vec3 d = x_i - x_build[i];
      // A particle that left through an open face forces the rebuild that removes it.
      if constexpr (Open) {
        if (left_face(x_i) >= 0) return std::numeric_limits<double>::infinity();
      }
      return dot(d, d);
    };
    double moved2 = 0.0;
    if (n_asleep == 0) {
      const std::size_t n = x.size();
#pragma omp parallel for num_threads(nt) schedule(static) reduction(max : moved2)
      for (std::size_t i = 0; i < n; ++i) moved2 = std::max(moved2, move(i));
    } else {  // the sleeping are held at rest
      const std::size_t nl = live_list.size();
#pragma omp parallel for num_threads(nt) schedule(static) reduction(max : moved2)
      for (std::size_t k = 0; k < nl; ++k)
        if (!asleep[live_list[k]]) moved2 = std::max(moved2, move(live_list[k]));
    }
    return moved2;
  };
  if (drag) return any_open ? pass.template operator()<true, true>() : pass.template operator()<true, false>();
  return any_open ? pass.template operator()<false, true>() : pass.template operator()<false, false>();
}

std::vector<std::uint32_t> SolverState::remove_leaving() {
  const std::size_t n = x.size();
  std::vector<std::uint32_t> kept;
  kept.reserve(n);
  const std::size_t first = gone.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int face = left_face(x[i]);
    if (face < 0) {
      kept.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    // A sleeping particle is held at rest inside the box: only an awake one can leave.
    gone.push_back(Removal{id[i], static_cast<std::uint32_t>(face), step_now, x[i], v[i], w[i], r[i], m[i]});
    slot[id[i]] = kGone;
  }
  std::sort(gone.begin() + static_cast<std::ptrdiff_t>(first), gone.end(),
            [](const Removal& a, const Removal& b) { return a.id < b.id; });
  return kept;
}

// Sleeping (Params::sleep). A particle falls asleep on its own, once it has been
// quiescent for the window: slow, and the net force on it (contacts, walls, gravity, gas)
// below sleep.force of its weight. Asleep, it is held at rest: not integrated, its pairs
// with sleeping partners and its wall contacts held as they were. Its pairs with awake
// partners are still evaluated every step (with it at rest), so an awake particle meets it
// as a fixed body, and its force is summed again from its pairs. It wakes, with the
// sleeping particles it touches, as soon as its external force has moved by more than
// wake_force of its weight, or its contact force by more than wake_force of its load (the
// larger of its weight and the sum of its contact forces' magnitudes when it fell asleep),
// from those it fell asleep under. While none sleeps, the first fall asleep together, once
// they are sleep.batch of all: with any asleep, every step takes the passes for sleepers
// (pair_forces, sum_forces), which cost more per particle they visit than the one-pass loop
// of an awake bed, so a few sleepers would slow a moving bed. Waiting only delays sleep.
//
// Why this is safe: a sleeping particle is never held against more than (sleep.force +
// wake_force) of its weight from outside, nor against a change of its contacts above
// wake_force of what they carry, however its neighbours move. A contact force change of a
// fraction f of the load L moves the particle by f L / k_n, i.e. f of its overlap: holding
// it instead changes positions (and so the porosity the gas sees) by at most wake_force of
// an overlap (about 1e-7 m at the base of the 6 mm bed). Measured against the load, not the
// weight, a grain at the base of a bed that carries 30 weights is not woken by the
// nanometre creep of its neighbours. Waking whole islands of the contact graph instead
// (Box2D's rule) would keep a whole bed awake for the few rattlers that never settle.
//
// A sleeping particle with no awake listed partner costs nothing; only the live ones
// (awake, or asleep beside an awake one) are visited, and a step in which all sleep is
// skipped. Every pass fixes its order, so sleeping is as independent of the thread count as
// the rest.

void SolverState::wake_on_forces() {
  if (n_asleep == 0) return;
  const std::size_t n = x.size();
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    wake[i] = asleep[i] && force_moved(i) ? 1 : 0;
    any = any || wake[i];
  }
  if (any) wake_marked();
}

void SolverState::wake_marked() {
  const std::size_t n = x.size();
  roused.clear();
  auto rouse = [&](std::uint32_t i) {
    if (!asleep[i]) return;
    roused.push_back(i);
    asleep[i] = 0;
    quiet[i] = 0;
    --n_asleep;
    ++sleep_stats.wakes;
    live[i] = 1;
    for (std::uint32_t p = pairs.row_start[i]; p < pairs.row_start[i + 1]; ++p) live[pairs.second[p]] = 1;
    for (std::uint32_t k = pairs.rev_start[i]; k < pairs.rev_start[i + 1]; ++k)
      live[pairs.first[pairs.rev_pair[k]]] = 1;
  };
  // The marked sleepers first, then each with the sleeping particles it touches (their
  // held contact with it is about to move): the same set whatever the particles' order.
  marked.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (wake[i] && asleep[i]) marked.push_back(static_cast<std::uint32_t>(i));
    wake[i] = 0;
  }
  for (std::uint32_t i : marked) {
    rouse(i);
    for (std::uint32_t p = pairs.row_start[i]; p < pairs.row_start[i + 1]; ++p)
      if (touching(p)) rouse(pairs.second[p]);
    for (std::uint32_t k = pairs.rev_start[i]; k < pairs.rev_start[i + 1]; ++k)
      if (touching(pairs.rev_pair[k])) rouse(pairs.first[pairs.rev_pair[k]]);
  }
  // The held pairs of the roused are held no more: their partners' sums again.
  for (std::uint32_t i : roused) {
    held_sum(i);
    for (std::uint32_t p = pairs.row_start[i]; p < pairs.row_start[i + 1]; ++p) held_sum(pairs.second[p]);
    for (std::uint32_t k = pairs.rev_start[i]; k < pairs.rev_start[i + 1]; ++k)
      held_sum(pairs.first[pairs.rev_pair[k]]);
  }
  live_dirty = true;
  ++revision;
  ++held_version;
}

void SolverState::fall_asleep() {
  const std::size_t n = x.size();
  if (n_asleep == 0) {
    // The first to fall asleep go together, once they are sleep.batch of the particles.
    std::size_t ready = 0;
    for (std::size_t i = 0; i < n; ++i) ready += quiet[i] >= sleep_window ? 1 : 0;
    if (ready == 0 || static_cast<double>(ready) < sleep.batch * static_cast<double>(n)) return;
    // Built at a rebuild only while some sleep (and kept by then): the first need it now.
    if (pairs.rev_start.size() != n + 1) build_reverse(n, pairs);
  }
  std::size_t fell = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (asleep[i] || quiet[i] < sleep_window) continue;
    asleep[i] = 1;
    ++fell;
    v[i] = w[i] = vp[i] = wp[i] = Vec3{};
    fc_rest[i] = fc[i];
    ext_rest[i] = rest_force(i);
    // Its load: the weight, or the contact forces it carries if more.
    double load = norm(fw[i]);
    for (std::uint32_t p = pairs.row_start[i]; p < pairs.row_start[i + 1]; ++p) load += norm(pf[p]);
    for (std::uint32_t k = pairs.rev_start[i]; k < pairs.rev_start[i + 1]; ++k)
      load += norm(pf[pairs.rev_pair[k]]);
    load = std::max(load, m[i] * std::sqrt(g2));
    load_limit2[i] = sleep.wake_force * sleep.wake_force * load * load;
  }
  if (fell == 0) return;
  n_asleep += fell;
  sleep_stats.sleeps += fell;
  mark_live();
  held_sums();
  ++revision;
  ++held_version;
}

void SolverState::mark_live() {
  const std::size_t n = x.size();
  for (std::size_t i = 0; i < n; ++i) live[i] = asleep[i] ? 0 : 1;
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const std::uint32_t i = pairs.first[p], j = pairs.second[p];
    if (asleep[i] != asleep[j]) live[i] = live[j] = 1;
  }
  live_dirty = true;
}

void SolverState::build_live_list() {
  live_list.clear();
  for (std::size_t i = 0; i < live.size(); ++i)
    if (live[i]) live_list.push_back(static_cast<std::uint32_t>(i));
  live_dirty = false;
}

void SolverState::after_step() {
  if (n_asleep > 0) {
    // Wake those whose force moved (marked by sum_forces), in slot order.
    bool any = false;
    for (std::uint32_t i : live_list) any = any || wake[i];
    if (any) wake_marked();
  }
  if (n_asleep < x.size()) ++revision;
  sleep_stats.particle_steps_slept += n_asleep;
  if (++since_check >= check_every) {
    since_check = 0;
    fall_asleep();
  }
}

namespace {

// A law with a kernel for zero friction (contact.hpp).
template <typename Law>
concept FrictionlessKernel = requires(const Law& law, const typename Law::Pair& pair, const Vec3& v) {
  { law.frictionless_force(pair, v, 0.0, v) } -> std::same_as<ContactForce>;
};

// The registry entry of `Law`.
template <typename Law>
ContactLawEntry law_entry() {
  ContactLawEntry e;
  e.contact_time = &Law::contact_time;
  e.stable_time_step = &Law::stable_time_step;
  e.engine = [](const ContactParams& c, bool rotation) -> std::unique_ptr<LawEngine> {
    if constexpr (FrictionlessKernel<Law>)
      if (c.friction == 0.0) return std::make_unique<EngineFor<Law, Tangential::kNone>>(c);
    if (!rotation) return std::make_unique<EngineFor<Law, Tangential::kNoTorque>>(c);
    return std::make_unique<EngineFor<Law, Tangential::kFull>>(c);
  };
  return e;
}

}  // namespace

const Registry<ContactLawEntry>& contact_laws() {
  static const Registry<ContactLawEntry> registry = [] {
    Registry<ContactLawEntry> r;
    r.add("linear_spring_dashpot", &law_entry<LinearSpringDashpot>,
          "linear spring-dashpot, Coulomb-limited tangential spring (PAPER.md §2)");
    return r;
  }();
  return registry;
}

struct Solver::Impl {
  std::unique_ptr<LawEngine> engine;  // the state and passes for params().contact_law
};

Solver::Solver(const Params& params, std::vector<Particle> particles)
    : params_(params), n_(particles.size()), impl_(std::make_unique<Impl>()) {
  impl_->engine = validate(params_, particles).engine(params_.contact, params_.rotation);
  LawEngine& s = *impl_->engine;
  for (const Particle& p : particles) s.r_max = std::max(s.r_max, p.radius);
  if (params_.skin == 0.0) params_.skin = 0.2 * s.r_max;  // 0.1 x the largest diameter
  s.walls = WallSet::from(params_.walls);
  s.g = params_.gravity;
  s.box = params_.walls;
  for (bool e : params_.walls.enabled) s.any_open = s.any_open || (params_.walls.remove_leaving && !e);
  s.dt = params_.dt;
  s.skin = params_.skin;
  s.nt = thread_count(params_, n_);

  const std::size_t n = n_;
  s.id.resize(n);
  s.slot.resize(n);
  s.x.resize(n); s.v.resize(n); s.w.resize(n);
  s.fc.assign(n, Vec3{}); s.tc.assign(n, Vec3{}); s.f_ext.assign(n, Vec3{});
  s.r.resize(n); s.m.resize(n); s.inv_m.resize(n); s.inv_i.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Particle& p = particles[i];
    s.id[i] = static_cast<std::uint32_t>(i);
    s.slot[i] = static_cast<std::uint32_t>(i);
    s.x[i] = p.position;
    s.v[i] = p.velocity;
    s.w[i] = params_.rotation ? p.angular_velocity : Vec3{};
    s.r[i] = p.radius;
    s.m[i] = sphere_mass(p.density, p.radius);
    s.inv_m[i] = 1.0 / s.m[i];
    // I = 2/5 m r^2 (solid sphere); no rotation: infinite inertia.
    s.inv_i[i] = params_.rotation ? 1.0 / (0.4 * s.m[i] * p.radius * p.radius) : 0.0;
  }
  s.vp = s.v;
  s.wp = s.w;
  if (params_.sleep.enabled) {
    const Sleep& z = params_.sleep;
    s.sleep = z;
    const double g2 = s.g2 = dot(s.g, s.g);
    s.speed2 = z.speed * z.speed;
    s.accel2 = z.force * z.force * g2;
    s.wake2 = z.wake_force * z.wake_force * g2;
    s.sleep_window = static_cast<std::uint32_t>(std::max(1.0, std::ceil(z.time / s.dt)));
    // A look at each particle's motion four times in the contact time of the lightest pair
    // (its shortest), and a look for sleepers every quarter of the window, at one of them.
    const double t_c = n > 0 ? default_time_step(params_, particles, 1.0) : 0.0;
    s.watch_every = static_cast<std::uint32_t>(std::clamp(std::floor(0.25 * t_c / s.dt), 1.0, 64.0));
    s.watch_every = std::min(s.watch_every, std::max<std::uint32_t>(1, s.sleep_window / 16));
    s.check_every = std::max<Tick>(s.watch_every, (s.sleep_window / 4) / s.watch_every * s.watch_every);
    s.asleep.assign(n, 0);
    s.live.assign(n, 1);
    s.wake.assign(n, 0);
    s.quiet.assign(n, 0);
    s.fc_rest.assign(n, Vec3{});
    s.ext_rest.assign(n, Vec3{});
    s.load_limit2.assign(n, 0.0);
    s.fw.assign(n, Vec3{});
    s.held_f.assign(n, Vec3{});
  }
  s.start();
}

namespace {
constexpr const char* kImageTag = "cgcosim dem_core solver, layout 4";
}

std::string Solver::save() const {
  const LawEngine& s = *impl_->engine;
  ByteWriter o;
  o.put(kImageTag);
  o.put(params_.contact_law);
  o.put(static_cast<std::uint64_t>(n_));
  o.put(steps_);
  s.save(o);
  s.save_law(o);
  return o.take();
}

void Solver::restore(std::string_view image) {
  ByteReader in(image, "the DEM checkpoint");
  std::string tag, law;
  in.get(tag);
  if (tag != kImageTag) throw RunError("the DEM checkpoint is of another layout ('" + tag.substr(0, 60) + "')");
  in.get(law);
  if (law != params_.contact_law)
    throw RunError("the DEM checkpoint is of the contact law '" + law + "', this run's is '" + params_.contact_law + "'");
  if (in.get<std::uint64_t>() != n_) throw RunError("the DEM checkpoint holds another number of particles");
  Tick steps = 0;
  in.get(steps);
  LawEngine& s = *impl_->engine;
  s.load(in);
  s.load_law(in);
  in.finish();
  steps_ = steps;
}

Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;

void Solver::set_external_forces(const std::vector<Vec3>& force) {
  CGC_ASSERT(force.size() == n_, "external force array has the wrong size");
  LawEngine& s = *impl_->engine;
  for (std::size_t i = 0; i < n_; ++i)
    if (s.slot[i] != SolverState::kGone) s.f_ext[s.slot[i]] = force[i];
}

void Solver::set_linearised_drag(const std::vector<double>& beta,
                                 const std::vector<Vec3>& gas_velocity) {
  LawEngine& s = *impl_->engine;
  if (beta.empty() && gas_velocity.empty()) {
    s.drag = false;
    s.beta.clear();
    s.u.clear();
    return;
  }
  CGC_ASSERT(beta.size() == n_ && gas_velocity.size() == n_, "drag arrays have the wrong size");
  s.beta.resize(s.x.size());
  s.u.resize(s.x.size());
  for (std::size_t i = 0; i < n_; ++i) {
    CGC_ASSERT(beta[i] >= 0.0, "drag coefficient beta must be >= 0");
    if (s.slot[i] == SolverState::kGone) continue;
    s.beta[s.slot[i]] = beta[i];
    s.u[s.slot[i]] = gas_velocity[i];
  }
  s.drag = true;
}

void Solver::advance(Tick steps) {
  CGC_ASSERT(steps >= 0, "advance() takes a number of steps >= 0");
  LawEngine& s = *impl_->engine;
  s.nt = thread_count(params_, n_);
  s.step_now = steps_;
  s.advance(steps);
  steps_ += steps;
}

namespace {
// A per-slot array by id, handed to `sink` in blocks of consecutive ids; a removed
// particle gets `as_left` of its Removal.
template <typename T, typename F>
void stream_by_id(const SolverState& s, const std::vector<T>& a, F as_left,
                  const std::function<void(std::span<const T>)>& sink) {
  // The particles that left, by id: they are met in that order.
  std::vector<std::pair<std::uint32_t, std::size_t>> left;  // id, entry of s.gone
  left.reserve(s.gone.size());
  for (std::size_t g = 0; g < s.gone.size(); ++g) left.emplace_back(s.gone[g].id, g);
  std::sort(left.begin(), left.end());
  auto next_left = left.begin();
  constexpr std::size_t kBlock = 4096;
  std::vector<T> block(std::min(kBlock, s.slot.size()));
  for (std::size_t first = 0; first < s.slot.size(); first += kBlock) {
    const std::size_t count = std::min(kBlock, s.slot.size() - first);
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint32_t at = s.slot[first + k];
      if (at != SolverState::kGone) {
        block[k] = a[at];
      } else {
        CGC_ASSERT(next_left != left.end() && next_left->first == first + k, "a removed particle is not in the list of those that left");
        block[k] = as_left(s.gone[(next_left++)->second]);
      }
    }
    sink(std::span<const T>(block.data(), count));
  }
}

// The same as one vector.
template <typename T, typename F>
std::vector<T> by_id(const SolverState& s, const std::vector<T>& a, F as_left) {
  std::vector<T> out;
  out.reserve(s.slot.size());
  stream_by_id<T>(s, a, as_left, [&](std::span<const T> b) { out.insert(out.end(), b.begin(), b.end()); });
  return out;
}
}  // namespace

std::size_t Solver::present() const { return impl_->engine->x.size(); }
const std::vector<Removal>& Solver::removed() const { return impl_->engine->gone; }

std::vector<Vec3> Solver::positions() const {
  return by_id(*impl_->engine, impl_->engine->x, [](const Removal& g) { return g.position; });
}
std::vector<Vec3> Solver::velocities() const {
  return by_id(*impl_->engine, impl_->engine->v, [](const Removal& g) { return g.velocity; });
}
std::vector<Vec3> Solver::angular_velocities() const {
  return by_id(*impl_->engine, impl_->engine->w, [](const Removal& g) { return g.angular_velocity; });
}
void Solver::stream(ById what, const std::function<void(std::span<const Vec3>)>& sink) const {
  const SolverState& s = *impl_->engine;
  switch (what) {
    case ById::kPosition: return stream_by_id<Vec3>(s, s.x, [](const Removal& g) { return g.position; }, sink);
    case ById::kVelocity: return stream_by_id<Vec3>(s, s.v, [](const Removal& g) { return g.velocity; }, sink);
    case ById::kAngularVelocity:
      return stream_by_id<Vec3>(s, s.w, [](const Removal& g) { return g.angular_velocity; }, sink);
  }
}
std::vector<double> Solver::radii() const {
  return by_id(*impl_->engine, impl_->engine->r, [](const Removal& g) { return g.radius; });
}
std::vector<double> Solver::masses() const {
  return by_id(*impl_->engine, impl_->engine->m, [](const Removal& g) { return g.mass; });
}
std::size_t Solver::neighbour_builds() const {
  return impl_->engine->builds;
}

SleepStats Solver::sleep_stats() const {
  SleepStats out = impl_->engine->sleep_stats;
  out.asleep = impl_->engine->n_asleep;
  return out;
}

std::vector<bool> Solver::asleep() const {
  const LawEngine& s = *impl_->engine;
  std::vector<bool> out(n_, false);
  for (std::size_t k = 0; k < s.asleep.size(); ++k) out[s.id[k]] = s.asleep[k] != 0;
  return out;
}

std::uint64_t Solver::revision() const { return impl_->engine->revision; }

std::vector<Vec3> Solver::contact_forces() const {
  return by_id(*impl_->engine, impl_->engine->fc, [](const Removal&) { return Vec3{}; });
}

std::vector<Solver::Spring> Solver::springs() const {
  const LawEngine& s = *impl_->engine;
  std::vector<Spring> out;
  for (std::size_t p = 0; p < s.pairs.size(); ++p) {
    if (!s.touching(p)) continue;
    const std::uint32_t a = s.id[s.pairs.first[p]], b = s.id[s.pairs.second[p]];
    out.push_back(a < b ? Spring{a, b, s.xi[p]} : Spring{b, a, -s.xi[p]});
  }
  std::sort(out.begin(), out.end(),
            [](const Spring& l, const Spring& q) { return l.i != q.i ? l.i < q.i : l.j < q.j; });
  return out;
}

std::vector<int> Solver::contact_counts() const {
  const LawEngine& s = *impl_->engine;
  std::vector<int> count(n_, 0);
  for (std::size_t p = 0; p < s.pairs.size(); ++p)
    if (s.touching(p)) {
      ++count[s.id[s.pairs.first[p]]];
      ++count[s.id[s.pairs.second[p]]];
    }
  return count;
}

Diagnostics Solver::diagnostics(bool with_elastic_energy) const {
  const LawEngine& s = *impl_->engine;
  if (!with_elastic_energy && s.diag_cached == s.revision) return s.diag;
  constexpr std::size_t kNobody = std::numeric_limits<std::size_t>::max();
  const int nt = thread_count(params_, n_);
  const std::size_t np = s.pairs.size(), n = s.x.size();  // the particles present
  auto pair_ratio = [&](std::size_t p) {
    return s.overlap(p) / (s.r[s.pairs.first[p]] + s.r[s.pairs.second[p]]);
  };
  auto wall_ratio = [&](std::size_t i) {
    double worst = 0.0;
    if (s.wall_at[i] == SolverState::kFar) return worst;  // out of every wall's reach
    for (int a = 0; a < 3; ++a) {
      double delta = 0.0, sign = 0.0;
      if (s.walls.touch(a, s.x[i], s.r[i], delta, sign)) worst = std::max(worst, delta / (2.0 * s.r[i]));
    }
    return worst;
  };
  auto kinetic = [&](std::size_t i) {
    return 0.5 * s.m[i] * dot(s.v[i], s.v[i]) +
           0.5 * (0.4 * s.m[i] * s.r[i] * s.r[i]) * dot(s.w[i], s.w[i]);
  };
  // With sleepers: what is not held lies in the rows of the live particles (every pair
  // with an awake member is in one): visits an awake live particle's walls (wall(i)) and
  // every pair of live row i that is not of two sleeping particles (pair(p)).
  auto unheld = [&](std::size_t i, auto&& wall, auto&& pair) {
    if (!s.live[i]) return;
    if (!s.asleep[i]) wall(i);
    for (std::uint32_t p = s.pairs.row_start[i]; p < s.pairs.row_start[i + 1]; ++p)
      if (!(s.asleep[i] && s.asleep[s.pairs.second[p]])) pair(p);
  };
  Diagnostics d;
  d.kinetic_energy = ordered_sum(n, nt, kinetic);  // a sleeping particle has none
  if (with_elastic_energy) d.elastic_energy = s.elastic_energy(nt);
  double worst = 0.0;  // max is order-independent
  if (s.n_asleep == 0) {
    const double contacts = ordered_sum(np, nt, [&](std::size_t p) { return s.touching(p) ? 1.0 : 0.0; });
    d.mean_contacts = n > 0 ? 2.0 * contacts / static_cast<double>(n) : 0.0;
#pragma omp parallel for num_threads(nt) schedule(static) reduction(max : worst)
    for (std::size_t p = 0; p < np; ++p)
      if (s.touching(p)) worst = std::max(worst, pair_ratio(p));
#pragma omp parallel for num_threads(nt) schedule(static) reduction(max : worst)
    for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, wall_ratio(i));
  } else {
    // Held pairs and walls from the cache; the rest from the live particles.
    if (s.held_cached != s.held_version) {
      std::size_t count = 0, who = kNobody;
      double held = 0.0;
      auto keep = [&](double ratio, std::size_t id) {
        if (ratio > held) held = ratio, who = id;
        else if (ratio == held && ratio > 0.0) who = std::min(who, id);
      };
      for (std::size_t p = 0; p < np; ++p)
        if (s.asleep[s.pairs.first[p]] && s.asleep[s.pairs.second[p]] && s.touching(p)) {
          ++count;
          keep(pair_ratio(p), std::min(s.id[s.pairs.first[p]], s.id[s.pairs.second[p]]));
        }
      for (std::size_t i = 0; i < n; ++i)
        if (s.asleep[i]) keep(wall_ratio(i), s.id[i]);
      s.held_contacts = count;
      s.held_worst = held;
      s.held_who = who;
      s.held_cached = s.held_version;
    }
    std::size_t contacts = s.held_contacts;
    worst = s.held_worst;
#pragma omp parallel for num_threads(nt) schedule(static) reduction(max : worst) reduction(+ : contacts)
    for (std::size_t i = 0; i < n; ++i)
      unheld(
          i, [&](std::size_t k) { worst = std::max(worst, wall_ratio(k)); },
          [&](std::uint32_t p) {
            if (!s.touching(p)) return;
            ++contacts;
            worst = std::max(worst, pair_ratio(p));
          });
    d.mean_contacts = n > 0 ? 2.0 * static_cast<double>(contacts) / static_cast<double>(n) : 0.0;
  }
  d.max_overlap_ratio = worst;
  if (worst > 0.0) {
    // Which particle: one serial pass over the contacts for the one whose ratio is `worst`
    // (the same expressions, so the same bits), the lowest id where several are. With
    // sleepers, the held part's is cached and the pass goes over the live rows only.
    std::size_t who = kNobody;
    auto pair_who = [&](std::size_t p) {
      if (s.touching(p) && pair_ratio(p) == worst)
        who = std::min<std::size_t>(who, std::min(s.id[s.pairs.first[p]], s.id[s.pairs.second[p]]));
    };
    auto wall_who = [&](std::size_t i) {
      if (wall_ratio(i) == worst) who = std::min<std::size_t>(who, s.id[i]);
    };
    if (s.n_asleep == 0) {
      for (std::size_t p = 0; p < np; ++p) pair_who(p);
      for (std::size_t i = 0; i < n; ++i) wall_who(i);
    } else {
      if (s.held_worst == worst) who = s.held_who;
      for (std::size_t i = 0; i < n; ++i) unheld(i, wall_who, pair_who);
    }
    d.max_overlap_particle = who == kNobody ? 0 : who;
  }
  d.bed_height = surface_height(s.x, s.r, s.box, 2.0 * s.r_max);
  if (!with_elastic_energy) {
    s.diag = d;
    s.diag_cached = s.revision;
  }
  return d;
}

}  // namespace cgc::dem
