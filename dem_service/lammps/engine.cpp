#include "engine.hpp"

#define LAMMPS_LIB_MPI
#include <library.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "core/bytes.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/sphere.hpp"
#include "core/text.hpp"
#include "dem/bed.hpp"
#include "dem/contact.hpp"
#include "dem/linear_spring_dashpot.hpp"
#include "dem/neighbour.hpp"
#include "dem/walls.hpp"

namespace cgc::dem_lammps {
namespace {

/// A number as LAMMPS input text, exact to the last bit.
std::string num(double v) { return exact_text(v); }

/// Broadcasts `bytes` from rank 0 in pieces MPI's int counts can hold.
void broadcast_bytes(std::string& bytes, MPI_Comm comm) {
  constexpr std::size_t kPiece = std::size_t{1} << 30;
  for (std::size_t at = 0; at < bytes.size(); at += kPiece)
    MPI_Bcast(bytes.data() + at, static_cast<int>(std::min(kPiece, bytes.size() - at)), MPI_BYTE, 0, comm);
}

}  // namespace

Engine::Engine(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &ranks_);
  // No screen or log output: a coupled run makes thousands of `run` commands. For a look
  // at what LAMMPS says (its errors among it), CGCOSIM_LAMMPS_SCREEN=1 keeps its screen
  // output (rank 0's, on stdout: the DEM's log under scripts/run).
  const bool screen = std::getenv("CGCOSIM_LAMMPS_SCREEN") != nullptr;
  const char* args[] = {"dem_lammps", "-log", "none", "-nocite", "-screen", "none"};
  lmp_ = lammps_open(screen ? 4 : 6, const_cast<char**>(args), comm_, nullptr);
  if (lmp_ == nullptr) throw RunError("LAMMPS did not start (lammps_open)");
  version_ = ::lammps_version(lmp_);
  if (!lammps_config_has_package("GRANULAR"))
    throw RunError("this LAMMPS library has no GRANULAR package (gran/hooke/history, wall/gran)");
}

Engine::~Engine() {
  if (lmp_ != nullptr) lammps_close(lmp_);
}

void Engine::check(const dem::Params& p, const std::vector<dem::Particle>& particles) {
  dem::checked_law(p);  // the contact parameters, as dem_core checks them
  if (p.contact_law != "linear_spring_dashpot")
    throw InputError("dem.contact_law", "the lammps engine runs linear_spring_dashpot only (LAMMPS "
                                        "gran/hooke/history), got '" + p.contact_law + "'");
  if (p.sleep.enabled)
    throw InputError("run.skip.sleep", "the lammps engine does not put particles to sleep (set it false, or "
                                       "dem.engine: native)");
  if (particles.empty()) throw InputError("particles", "the lammps engine needs at least one particle");
  if (!(p.dt > 0.0) || !std::isfinite(p.dt)) throw InputError("dem.time_step", "must be > 0 s");
  const dem::Particle& first = particles.front();
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const dem::Particle& q = particles[i];
    if (std::fabs(q.radius - first.radius) > 1e-12 * first.radius ||
        std::fabs(q.density - first.density) > 1e-12 * first.density) {
      std::ostringstream m;
      m << "the lammps engine needs particles of one radius and density (LAMMPS gran/hooke/history "
           "takes one damping rate gamma_n = C_n / m_eff for every pair): particle "
        << i << " has radius " << q.radius << " m and density " << q.density << " kg/m^3, particle 0 "
        << first.radius << " m and " << first.density << " kg/m^3 (use dem.engine: native)";
      throw InputError("particles", m.str());
    }
  }
  for (int a = 0; a < 3; ++a)
    if (p.walls.enabled[2 * a] && p.walls.enabled[2 * a + 1] && !(p.walls.hi[a] - p.walls.lo[a] > 2.0 * first.radius))
      throw InputError("dem.walls", "the box must be wider than a diameter along axis " + std::to_string(a));
}

// ------------------------------------------------------------------ the leader's calls

void Engine::setup(const dem::Params& p, const std::vector<dem::Particle>& particles) {
  check(p, particles);
  ByteWriter o;
  o.item(p.gravity, p.contact, p.walls, p.dt, p.skin, p.rotation);
  o.put(particles);
  std::string payload = o.take();
  announce(kSetup, payload);
  run(kSetup, payload);
}

void Engine::set_external_forces(const std::vector<Vec3>& force) {
  if (force.size() != size()) throw RunError("set_external_forces: " + std::to_string(force.size()) +
                                             " forces for " + std::to_string(size()) + " particles");
  ByteWriter o;
  o.put(force);
  std::string payload = o.take();
  announce(kForces, payload);
  run(kForces, payload);
}

void Engine::advance(Tick steps) {
  if (steps <= 0) return;
  ByteWriter o;
  o.put(steps);
  std::string payload = o.take();
  announce(kAdvance, payload);
  run(kAdvance, payload);
}

void Engine::gather() {
  std::string none;
  announce(kGather, none);
  run(kGather, none);
}

void Engine::stop() {
  std::string none;
  announce(kStop, none);
}

void Engine::follow() {
  std::string payload;
  for (;;) {
    const Op op = await(payload);
    if (op == kStop) return;
    try {
      run(op, payload);
    } catch (const std::exception& e) {  // out of step with the leader: end the job
      log::error("rank ", rank_, ": ", e.what());
      MPI_Abort(comm_, 1);
    }
  }
}

// ------------------------------------------------------------------ between the ranks

void Engine::announce(Op op, std::string& payload) {
  if (ranks_ == 1) return;
  int head = op;
  MPI_Request request;
  MPI_Ibcast(&head, 1, MPI_INT, 0, comm_, &request);  // the others wait in a nonblocking one
  MPI_Wait(&request, MPI_STATUS_IGNORE);
  std::uint64_t size = payload.size();
  MPI_Bcast(&size, 1, MPI_UINT64_T, 0, comm_);
  broadcast_bytes(payload, comm_);
}

Engine::Op Engine::await(std::string& payload) {
  int head = kStop;
  MPI_Request request;
  MPI_Ibcast(&head, 1, MPI_INT, 0, comm_, &request);
  // Poll with naps that grow from 20 us to 2 ms: a blocking broadcast would spin on a core
  // while the coupler and the gas compute; a 2 ms nap costs a coupling step of ~0.1 s little.
  int done = 0;
  useconds_t nap = 20;
  for (;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) break;
    usleep(nap);
    nap = std::min<useconds_t>(2 * nap, 2000);
  }
  std::uint64_t size = 0;
  MPI_Bcast(&size, 1, MPI_UINT64_T, 0, comm_);
  payload.assign(size, '\0');
  broadcast_bytes(payload, comm_);
  return static_cast<Op>(head);
}

void Engine::run(Op op, const std::string& payload) {
  switch (op) {
    case kSetup:
      do_setup(payload);
      break;
    case kForces: {
      ByteReader in(payload, "the forces");
      std::vector<Vec3> f;
      in.get(f, size(), "forces");
      in.finish();
      for (std::size_t i = 0; i < f.size(); ++i)
        for (int k = 0; k < 3; ++k) force_[3 * i + static_cast<std::size_t>(k)] = f[i][k];
      break;
    }
    case kAdvance: {
      ByteReader in(payload, "the advance");
      Tick steps = 0;
      in.get(steps);
      in.finish();
      // The first run sets LAMMPS up (neighbour lists, forces); later ones skip that
      // (pre no: the forces are recomputed, with the new external force, and the lists kept,
      // as a run that went on would), and the timing summary (post no).
      command("run " + std::to_string(steps) + (steps_ > 0 ? " pre no post no" : " post no"));
      steps_ += steps;
      break;
    }
    case kGather:
      do_gather();
      break;
    case kStop:
      break;
  }
}

void Engine::command(const std::string& text) {
  lammps_command(lmp_, text.c_str());  // LAMMPS stops the MPI job on an error (no exceptions built in)
}

void Engine::external_force(void* self, std::int64_t /*step*/, int nlocal, int* ids, double** /*x*/, double** f) {
  const Engine& e = *static_cast<const Engine*>(self);
  for (int i = 0; i < nlocal; ++i) {
    const double* from = &e.force_[3 * static_cast<std::size_t>(ids[i] - 1)];
    f[i][0] = from[0];
    f[i][1] = from[1];
    f[i][2] = from[2];
  }
}

void Engine::do_setup(const std::string& payload) {
  ByteReader in(payload, "the setup");
  dem::Params p;
  in.get(p.gravity);
  in.get(p.contact);
  in.get(p.walls);
  in.get(p.dt);
  in.get(p.skin);
  in.get(p.rotation);
  std::vector<dem::Particle> particles;
  in.get(particles);
  in.finish();

  if (built_) command("clear");
  params_ = p;
  const std::size_t n = particles.size();
  r_.resize(n);
  m_.resize(n);
  x_.resize(n);
  v_.resize(n);
  w_.resize(n);
  force_.assign(3 * n, 0.0);
  steps_ = 0;
  double r_max = 0.0;
  Vec3 lo = p.walls.lo, hi = p.walls.hi;
  for (std::size_t i = 0; i < n; ++i) {
    const dem::Particle& q = particles[i];
    r_[i] = q.radius;
    m_[i] = sphere_mass(q.density, q.radius);
    x_[i] = q.position;
    v_[i] = q.velocity;
    w_[i] = q.angular_velocity;
    r_max = std::max(r_max, q.radius);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], q.position[a] - q.radius);
      hi[a] = std::max(hi[a], q.position[a] + q.radius);
    }
  }
  params_.skin = p.skin > 0.0 ? p.skin : 0.1 * 2.0 * r_max;  // dem_core's default (Params::skin)

  // The law's coefficients (dem/linear_spring_dashpot.hpp): LAMMPS multiplies gamma by m_eff.
  const dem::ContactParams& c = p.contact;
  const double zeta = dem::LinearSpringDashpot::damping_ratio(c.restitution);
  const double m = m_.front();  // check(): every particle has this mass
  const double gn_pair = 2.0 * zeta * std::sqrt(c.k_n / (0.5 * m));
  const double gn_wall = 2.0 * zeta * std::sqrt(c.k_n / m);
  const double k_t = c.k_t_ratio * c.k_n;

  // The domain: the box and every particle, with room for a diameter and the skin; an axis
  // with a face open is shrink-wrapped (m) so that particles leaving through it stay.
  const double pad = 2.0 * r_max + params_.skin;
  std::string boundary;
  for (int a = 0; a < 3; ++a) boundary += (p.walls.enabled[2 * a] && p.walls.enabled[2 * a + 1]) ? " f" : " m";
  std::ostringstream in_text;
  in_text << "units si\ndimension 3\natom_style sphere\natom_modify map yes\nboundary" << boundary << "\n"
          << "newton on\ncomm_modify vel yes\n"
          << "region cgc_box block " << num(lo.x - pad) << " " << num(hi.x + pad) << " " << num(lo.y - pad) << " "
          << num(hi.y + pad) << " " << num(lo.z - pad) << " " << num(hi.z + pad) << " units box\n"
          << "create_box 1 cgc_box\n";
  lammps_commands_string(lmp_, in_text.str().c_str());

  // The particles, on every rank (each keeps those in its sub-domain), ids 1..N.
  std::vector<int> ids(n), types(n, 1);
  std::vector<double> xs(3 * n), vs(3 * n), ws(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    ids[i] = static_cast<int>(i + 1);
    for (int k = 0; k < 3; ++k) {
      xs[3 * i + static_cast<std::size_t>(k)] = x_[i][k];
      vs[3 * i + static_cast<std::size_t>(k)] = v_[i][k];
      ws[3 * i + static_cast<std::size_t>(k)] = w_[i][k];
    }
  }
  lammps_create_atoms(lmp_, static_cast<int>(n), ids.data(), types.data(), xs.data(), vs.data(), nullptr, 0);
  if (static_cast<std::size_t>(lammps_get_natoms(lmp_)) != n)
    throw RunError("LAMMPS created " + std::to_string(lammps_get_natoms(lmp_)) + " of " + std::to_string(n) +
                   " particles");
  lammps_scatter_atoms(lmp_, const_cast<char*>("radius"), 1, 1, r_.data());
  lammps_scatter_atoms(lmp_, const_cast<char*>("rmass"), 1, 1, m_.data());
  lammps_scatter_atoms(lmp_, const_cast<char*>("omega"), 1, 3, ws.data());

  std::ostringstream model;
  model << "neighbor " << num(params_.skin) << " bin\nneigh_modify delay 0 every 1 check yes\n"
        << "pair_style gran/hooke/history " << num(c.k_n) << " " << num(k_t) << " " << num(gn_pair) << " "
        << num(c.damping_t_ratio * gn_pair) << " " << num(c.friction) << " 1\npair_coeff * *\n";
  const char* axis = "xyz";
  for (int a = 0; a < 3; ++a) {
    if (!p.walls.enabled[2 * a] && !p.walls.enabled[2 * a + 1]) continue;
    model << "fix cgc_wall_" << axis[a] << " all wall/gran hooke/history " << num(c.k_n) << " " << num(k_t) << " "
          << num(gn_wall) << " " << num(c.damping_t_ratio * gn_wall) << " " << num(c.friction) << " 1 " << axis[a]
          << "plane " << (p.walls.enabled[2 * a] ? num(p.walls.lo[a]) : "NULL") << " "
          << (p.walls.enabled[2 * a + 1] ? num(p.walls.hi[a]) : "NULL") << "\n";
  }
  const double g = std::sqrt(dot(p.gravity, p.gravity));
  if (g > 0.0)
    model << "fix cgc_gravity all gravity " << num(g) << " vector " << num(p.gravity.x) << " " << num(p.gravity.y)
          << " " << num(p.gravity.z) << "\n";
  model << "fix cgc_external all external pf/callback 1 1\n"
        << "fix cgc_integrate all " << (p.rotation ? "nve/sphere" : "nve") << "\n"
        << "timestep " << num(p.dt) << "\nthermo_style custom step\nthermo 0\n";
  lammps_commands_string(lmp_, model.str().c_str());
  lammps_set_fix_external_callback(lmp_, "cgc_external", &Engine::external_force, this);
  if (ranks_ > 1)  // the bed fills the lower part of a tall box: share the particles out
    lammps_commands_string(lmp_, "balance 1.0 shift xyz 20 1.0\nfix cgc_balance all balance 1000 1.1 shift xyz 10 1.05\n");
  built_ = true;
  if (leader())
    log::info("LAMMPS ", version_, " on ", ranks_, " MPI rank(s): gran/hooke/history k_n ", c.k_n, " k_t ", k_t,
              " gamma_n ", gn_pair, " (walls ", gn_wall, ") 1/s, mu ", c.friction, ", skin ", params_.skin, " m");
}

void Engine::do_gather() {
  const std::size_t n = size();
  std::vector<double> buffer(3 * n);
  for (auto [name, to] : {std::pair{"x", &x_}, std::pair{"v", &v_}, std::pair{"omega", &w_}}) {
    lammps_gather_atoms(lmp_, const_cast<char*>(name), 1, 3, buffer.data());
    for (std::size_t i = 0; i < n; ++i) (*to)[i] = {buffer[3 * i], buffer[3 * i + 1], buffer[3 * i + 2]};
  }
}

// ------------------------------------------------------------------ diagnostics

dem::Diagnostics Engine::diagnostics() const {
  dem::Diagnostics d;
  const std::size_t n = size();
  if (n == 0) return d;
  double r_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    d.kinetic_energy += 0.5 * m_[i] * dot(v_[i], v_[i]) + 0.5 * (0.4 * m_[i] * r_[i] * r_[i]) * dot(w_[i], w_[i]);
    r_max = std::max(r_max, r_[i]);
  }
  // Touching pairs: dem_core's half list with no skin holds exactly the pairs closer than
  // r_i + r_j (particles sorted by cell first, as it requires).
  const dem::CellGrid grid = dem::make_grid(x_, 2.0 * r_max, 1);
  const std::vector<std::uint32_t> order = dem::cell_order(grid, x_, 1);
  std::vector<Vec3> xs(n);
  std::vector<double> rs(n);
  for (std::size_t k = 0; k < n; ++k) {
    xs[k] = x_[order[k]];
    rs[k] = r_[order[k]];
  }
  dem::PairList list;
  dem::build_pairs(grid, xs, rs, 0.0, 1, false, list);
  std::size_t contacts = 0, who = 0;
  double worst = 0.0;
  for (std::size_t q = 0; q < list.size(); ++q) {
    const std::uint32_t i = list.first[q], j = list.second[q];
    const Vec3 dx = xs[i] - xs[j];
    const double dist = std::sqrt(dot(dx, dx)), reach = rs[i] + rs[j];
    if (!(dist < reach)) continue;
    ++contacts;
    // The particle of the deepest contact (dem::Diagnostics): the lower id, the lowest on a tie.
    const double ratio = (reach - dist) / reach;
    const std::size_t id = std::min(order[i], order[j]);
    if (ratio > worst || (ratio == worst && id < who)) who = id;
    worst = std::max(worst, ratio);
  }
  const dem::WallSet walls = dem::WallSet::from(params_.walls);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      double delta = 0.0, sign = 0.0;
      if (!walls.touch(a, x_[i], r_[i], delta, sign)) continue;
      const double ratio = delta / (2.0 * r_[i]);
      if (ratio > worst || (ratio == worst && i < who)) who = i;
      worst = std::max(worst, ratio);
    }
  d.mean_contacts = 2.0 * static_cast<double>(contacts) / static_cast<double>(n);
  d.max_overlap_ratio = worst;
  d.max_overlap_particle = worst > 0.0 ? who : 0;
  d.bed_height = dem::surface_height(x_, r_, params_.walls, 2.0 * r_max);
  return d;
}

}  // namespace cgc::dem_lammps
