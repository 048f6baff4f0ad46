// The DEM solver. One step (velocity Verlet; Allen & Tildesley 2017 §3.2.1, as LAMMPS
// fix nve/sphere):
//   1. half kick with the forces of the previous step, drift a full step;
//   2. rebuild the neighbour list if a particle has moved half the skin (sorting the
//      particles by cell and carrying every contact's tangential spring over);
//   3. each listed pair's contact force, once (parallel over the first particles i of
//      the pairs, no atomics): i sums its own pairs at once, the pair keeps the force
//      and the other particle's torque for it;
//   4. each particle adds the pairs it is second in, in a fixed order, then its walls;
//      second half kick.
// Steps 3 and 4 fix every floating-point order independently of the thread count, so
// results are bit-identical for any number of threads (DESIGN.md, Conventions).
//
// The dashpots see a predicted full-step velocity v(t+dt) ~ v(t+dt/2) + dt/2 a(t)
// (Groot & Warren 1997, J. Chem. Phys. 107:4423, lambda = 1/2) rather than the half-step
// velocity LAMMPS uses: that removes the O(dt) restitution bias of the lagging dashpot
// (4 % at t_c / 20 for e = 0.5) and makes the contact time exact to 3e-4 at t_c / 20.
// The linearised drag is integrated with the trapezoidal rule, implicitly in the second
// half kick, so it is stable for any beta.
//
// The contact law (contact.hpp) is a template parameter: EngineFor<Law> is the solver's
// state with the law and its per-pair constants, and its passes over the contacts
// (rebuild, pair_forces, sum_forces, elastic_energy) are compiled for that law. The law is
// chosen once per Solver (contact_laws(), below); a whole advance() is one virtual call and
// the law's kernel is inline in the contact loop.
#include "dem/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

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

// a[new] = a[order[new]] for a per-particle array.
template <typename T>
void permute(std::vector<T>& a, const std::vector<std::uint32_t>& order, int threads) {
  std::vector<T> out(a.size());
  const std::size_t n = a.size();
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

  // Per particle, in memory order (sorted by cell at each rebuild).
  std::vector<std::uint32_t> id;    // particle id of each slot
  std::vector<std::uint32_t> slot;  // slot of each id
  std::vector<Vec3> x, v, w;        // [m], [m/s], [rad/s]
  std::vector<Vec3> fc, tc;         // contact + wall force [N] and torque [N m] of the last step
  std::vector<Vec3> f_ext, u;       // external force [N], gas velocity of the drag [m/s]
  std::vector<Vec3> x_build;        // position at the last rebuild [m]
  std::vector<Vec3> vp, wp;         // predicted full-step velocities for the dashpots
  std::vector<double> r, m, inv_m, inv_i, beta;  // [m], [kg], [1/kg], [1/(kg m^2)], [kg/s]
  std::vector<WallSprings> xi_wall;  // [m]

  // Per listed pair.
  PairList pairs;
  std::vector<Vec3> xi;     // tangential spring, i relative to j [m]
  std::vector<Vec3> pf;     // force on i [N] (j gets -pf)
  std::vector<Vec3> ptj;    // torque on j [N m]

  double kick_drift();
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
};

namespace {

// The solver for the contact law `Law` (contact.hpp).
template <typename Law>
class EngineFor final : public LawEngine {
 public:
  explicit EngineFor(const ContactParams& c) : law(Law::from(c)) {}

  void start() override {
    rebuild();
    // Forces at t = 0 for the first half kick; no spring increment (no step behind).
    pair_forces(0.0);
    sum_forces(0.0, false);
  }

  void advance(Tick steps) override {
    const double trigger = 0.25 * skin * skin;  // (skin / 2)^2
    for (Tick k = 0; k < steps; ++k) {
      if (kick_drift() > trigger) rebuild();
      pair_forces(dt);
      sum_forces(dt, true);
    }
  }

  double elastic_energy(int threads) const override;

 private:
  Law law;
  std::vector<typename Law::Pair> pc;  // the law's constants of each listed pair

  void rebuild();
  void pair_forces(double dt_hist);
  void sum_forces(double dt_hist, bool kick);
};

}  // namespace

template <typename Law>
void EngineFor<Law>::rebuild() {
  const std::size_t n = x.size();
  const CellGrid grid = make_grid(x, 2.0 * r_max + skin, nt);
  const std::vector<std::uint32_t> order = cell_order(grid, x, nt);
  std::vector<std::uint32_t> new_slot(n);
  for (std::size_t k = 0; k < n; ++k) new_slot[order[k]] = static_cast<std::uint32_t>(k);

  // fc and tc are not permuted: a rebuild is always followed by a force evaluation.
  // Carry the springs of the old pairs, keyed by the lower new slot (oriented from it).
  std::vector<std::uint32_t> carry_start(n + 1, 0);
  const std::size_t old_pairs = pairs.size();
  for (std::size_t p = 0; p < old_pairs; ++p) {
    if (xi[p].x == 0.0 && xi[p].y == 0.0 && xi[p].z == 0.0) continue;
    const std::uint32_t a = new_slot[pairs.first[p]], b = new_slot[pairs.second[p]];
    ++carry_start[std::min(a, b) + 1];
  }
  for (std::size_t k = 0; k < n; ++k) carry_start[k + 1] += carry_start[k];
  std::vector<std::uint32_t> carry_partner(carry_start[n]);
  std::vector<Vec3> carry_xi(carry_start[n]);
  {
    std::vector<std::uint32_t> fill(carry_start.begin(), carry_start.end() - 1);
    for (std::size_t p = 0; p < old_pairs; ++p) {
      if (xi[p].x == 0.0 && xi[p].y == 0.0 && xi[p].z == 0.0) continue;
      const std::uint32_t a = new_slot[pairs.first[p]], b = new_slot[pairs.second[p]];
      const std::uint32_t key = std::min(a, b);
      const std::uint32_t at = fill[key]++;
      carry_partner[at] = std::max(a, b);
      carry_xi[at] = a < b ? xi[p] : -xi[p];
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
  permute(xi_wall, order, nt);
  if (drag) {
    permute(u, order, nt);
    permute(beta, order, nt);
  }
  for (std::size_t k = 0; k < n; ++k) slot[id[k]] = static_cast<std::uint32_t>(k);

  build_pairs(grid, x, r, skin, nt, pairs);
  const std::size_t np = pairs.size();
  xi.assign(np, Vec3{});
  pf.resize(np);
  ptj.resize(np);
  pc.resize(np);
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t p = 0; p < np; ++p) {
    const std::uint32_t i = pairs.first[p], j = pairs.second[p];
    pc[p] = law.pair(m[i] * m[j] / (m[i] + m[j]), r[i] * r[j] / (r[i] + r[j]));
    for (std::uint32_t q = carry_start[i]; q < carry_start[i + 1]; ++q)
      if (carry_partner[q] == j) {
        xi[p] = carry_xi[q];
        break;
      }
  }
  x_build = x;
  ++builds;
}

template <typename Law>
void EngineFor<Law>::pair_forces(double dt_hist) {
  const std::size_t n = x.size();
  const std::uint32_t* row = pairs.row_start.data();
  const std::uint32_t* second = pairs.second.data();
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x_i = x[i];
    const double ri = r[i];
    // Pass 1, branch-free: which of i's listed pairs touch (most rows hold < 16; longer
    // rows are done in pieces). Clearing the force of every listed pair and the spring
    // of those apart avoids an unpredictable branch per pair.
    std::uint32_t touching[16];
    Vec3 fi{}, ti{};
    for (std::uint32_t from = row[i]; from < row[i + 1]; from += 16) {
      const std::uint32_t to = std::min<std::uint32_t>(row[i + 1], from + 16);
      unsigned count = 0;
      for (std::uint32_t p = from; p < to; ++p) {
        const std::uint32_t j = second[p];
        const Vec3 d = x_i - x[j];
        const double rs = ri + r[j];
        const bool touch = dot(d, d) < rs * rs;
        touching[count] = p;
        count += touch ? 1u : 0u;
        xi[p] *= touch ? 1.0 : 0.0;
        pf[p] = Vec3{};
        ptj[p] = Vec3{};
      }
      // Pass 2: the contact law on the touching pairs only.
      for (unsigned k = 0; k < count; ++k) {
        const std::uint32_t p = touching[k];
        const std::uint32_t j = second[p];
        const Vec3 d = x_i - x[j];
        const double rs = ri + r[j];
        const double dist = std::sqrt(dot(d, d));
        const Vec3 nv = d * (1.0 / dist);
        const double hd = 0.5 * (rs - dist);
        // Contact point mid-overlap: lever arms r - delta/2 add up to the centre
        // distance, so pair torques conserve angular momentum exactly.
        const double ai = ri - hd, aj = r[j] - hd;
        const Vec3 v_rel = vp[i] - vp[j] - cross(ai * wp[i] + aj * wp[j], nv);
        const Vec3 v_mid = v[i] - v[j] - cross(ai * w[i] + aj * w[j], nv);
        const ContactForce f = law.force(pc[p], nv, 2.0 * hd, v_rel, v_mid, xi[p], dt_hist);
        // Torques -(r - delta/2) n x F_t on both (sign: walls.hpp).
        const Vec3 nxt = cross(nv, f.tangential);
        fi += f.total;
        ti -= ai * nxt;
        pf[p] = f.total;
        ptj[p] = -aj * nxt;
      }
    }
    fc[i] = fi;
    tc[i] = ti;
  }
}

template <typename Law>
void EngineFor<Law>::sum_forces(double dt_hist, bool kick) {
  const std::size_t n = x.size();
  const double h = 0.5 * dt;
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 f = fc[i], t = tc[i];  // i's own pairs (pair_forces)
    for (std::uint32_t k = pairs.rev_start[i]; k < pairs.rev_start[i + 1]; ++k) {
      const std::uint32_t p = pairs.rev_pair[k];
      f -= pf[p];
      t += ptj[p];
    }
    add_wall_forces(law, walls, x[i], vp[i], wp[i], v[i], w[i], r[i], m[i], xi_wall[i].axis,
                    dt_hist, f, t);
    fc[i] = f;
    tc[i] = t;
    if (!kick) continue;
    const Vec3 a = (f + f_ext[i]) * inv_m[i] + g;
    if (drag) {
      const double bh = h * beta[i] * inv_m[i];
      v[i] = (v[i] + h * a + bh * u[i]) * (1.0 / (1.0 + bh));
    } else {
      v[i] += h * a;
    }
    w[i] += (h * inv_i[i]) * t;
  }
}

template <typename Law>
double EngineFor<Law>::elastic_energy(int threads) const {
  const std::size_t n = x.size(), np = pairs.size();
  double e = ordered_sum(np, threads, [&](std::size_t p) {
    const double delta = overlap(p);
    if (!(delta > 0.0)) return 0.0;
    return law.elastic_energy(pc[p], delta, xi[p]);
  });
  e += ordered_sum(n, threads, [&](std::size_t i) {
    double ei = 0.0;
    for (int a = 0; a < 3; ++a) {
      double delta = 0.0, sign = 0.0;
      if (walls.touch(a, x[i], r[i], delta, sign))
        ei += law.elastic_energy(law.pair(m[i], r[i]), delta, xi_wall[i].axis[a]);
    }
    return ei;
  });
  return e;
}

double SolverState::kick_drift() {
  const std::size_t n = x.size();
  const double h = 0.5 * dt;
  double moved2 = 0.0;
#pragma omp parallel for num_threads(nt) schedule(static) reduction(max : moved2)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 a = (fc[i] + f_ext[i]) * inv_m[i] + g;
    if (drag) a += (beta[i] * inv_m[i]) * (u[i] - v[i]);
    v[i] += h * a;
    w[i] += (h * inv_i[i]) * tc[i];
    x[i] += dt * v[i];
    vp[i] = v[i] + h * a;
    wp[i] = w[i] + (h * inv_i[i]) * tc[i];
    const Vec3 d = x[i] - x_build[i];
    moved2 = std::max(moved2, dot(d, d));
  }
  return moved2;
}

namespace {

// The registry entry of `Law`.
template <typename Law>
ContactLawEntry law_entry() {
  ContactLawEntry e;
  e.contact_time = &Law::contact_time;
  e.stable_time_step = &Law::stable_time_step;
  e.engine = [](const ContactParams& c) -> std::unique_ptr<LawEngine> {
    return std::make_unique<EngineFor<Law>>(c);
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
  impl_->engine = validate(params_, particles).engine(params_.contact);
  LawEngine& s = *impl_->engine;
  for (const Particle& p : particles) s.r_max = std::max(s.r_max, p.radius);
  if (params_.skin == 0.0) params_.skin = 0.2 * s.r_max;  // 0.1 x the largest diameter
  s.walls = WallSet::from(params_.walls);
  s.g = params_.gravity;
  s.box = params_.walls;
  s.dt = params_.dt;
  s.skin = params_.skin;
  s.nt = thread_count(params_, n_);

  const std::size_t n = n_;
  s.id.resize(n);
  s.slot.resize(n);
  s.x.resize(n); s.v.resize(n); s.w.resize(n);
  s.fc.assign(n, Vec3{}); s.tc.assign(n, Vec3{}); s.f_ext.assign(n, Vec3{});
  s.r.resize(n); s.m.resize(n); s.inv_m.resize(n); s.inv_i.resize(n);
  s.xi_wall.assign(n, WallSprings{});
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
  s.start();
}

Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;

void Solver::set_external_forces(const std::vector<Vec3>& force) {
  CGC_ASSERT(force.size() == n_, "external force array has the wrong size");
  LawEngine& s = *impl_->engine;
  for (std::size_t i = 0; i < n_; ++i) s.f_ext[s.slot[i]] = force[i];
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
  s.beta.resize(n_);
  s.u.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    CGC_ASSERT(beta[i] >= 0.0, "drag coefficient beta must be >= 0");
    s.beta[s.slot[i]] = beta[i];
    s.u[s.slot[i]] = gas_velocity[i];
  }
  s.drag = true;
}

void Solver::advance(Tick steps) {
  CGC_ASSERT(steps >= 0, "advance() takes a number of steps >= 0");
  LawEngine& s = *impl_->engine;
  s.nt = thread_count(params_, n_);
  s.advance(steps);
  steps_ += steps;
}

namespace {
template <typename T>
std::vector<T> by_id(const std::vector<T>& a, const std::vector<std::uint32_t>& id) {
  std::vector<T> out(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) out[id[k]] = a[k];
  return out;
}
}  // namespace

std::vector<Vec3> Solver::positions() const {
  return by_id(impl_->engine->x, impl_->engine->id);
}
std::vector<Vec3> Solver::velocities() const {
  return by_id(impl_->engine->v, impl_->engine->id);
}
std::vector<Vec3> Solver::angular_velocities() const {
  return by_id(impl_->engine->w, impl_->engine->id);
}
std::vector<double> Solver::radii() const {
  return by_id(impl_->engine->r, impl_->engine->id);
}
std::vector<double> Solver::masses() const {
  return by_id(impl_->engine->m, impl_->engine->id);
}
std::size_t Solver::neighbour_builds() const {
  return impl_->engine->builds;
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

Diagnostics Solver::diagnostics() const {
  const LawEngine& s = *impl_->engine;
  const int nt = thread_count(params_, n_);
  Diagnostics d;
  d.kinetic_energy = ordered_sum(n_, nt, [&](std::size_t i) {
    return 0.5 * s.m[i] * dot(s.v[i], s.v[i]) +
           0.5 * (0.4 * s.m[i] * s.r[i] * s.r[i]) * dot(s.w[i], s.w[i]);
  });
  d.elastic_energy = s.elastic_energy(nt);
  const std::size_t np = s.pairs.size();
  const double contacts = ordered_sum(np, nt, [&](std::size_t p) { return s.touching(p) ? 1.0 : 0.0; });
  d.mean_contacts = n_ > 0 ? 2.0 * contacts / static_cast<double>(n_) : 0.0;
  double worst = 0.0;  // max is order-independent
#pragma omp parallel for num_threads(nt) schedule(static) reduction(max : worst)
  for (std::size_t p = 0; p < np; ++p)
    if (s.touching(p))
      worst = std::max(worst, s.overlap(p) / (s.r[s.pairs.first[p]] + s.r[s.pairs.second[p]]));
#pragma omp parallel for num_threads(nt) schedule(static) reduction(max : worst)
  for (std::size_t i = 0; i < n_; ++i)
    for (int a = 0; a < 3; ++a) {
      double delta = 0.0, sign = 0.0;
      if (s.walls.touch(a, s.x[i], s.r[i], delta, sign)) worst = std::max(worst, delta / (2.0 * s.r[i]));
    }
  d.max_overlap_ratio = worst;
  d.bed_height = surface_height(s.x, s.r, s.box, 2.0 * s.r_max);
  return d;
}

}  // namespace cgc::dem
