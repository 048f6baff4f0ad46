#include "app/scene.hpp"

#include "app/guards.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "app/scheme.hpp"
#include "app/state.hpp"
#include "core/error.hpp"
#include "core/lattice.hpp"
#include "coupling/drag.hpp"
#include "coupling/mapping.hpp"
#include "plumbing/h5.hpp"
#include "plumbing/wire_size.hpp"

namespace cgc::coupler {
namespace {

using plumbing::SceneReader;

std::string fnv1a_hex(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::array<int, 3> cell_counts(SceneReader& r) {
  const std::vector<double> c = r.numbers({"fluid.cells", std::vector<double>{1, 1, 1}, 1, 1e4, 3, 3, "",
                                           "gas cells along x, y, z"});
  std::array<int, 3> out{};
  for (int k = 0; k < 3; ++k) {
    if (c[k] != std::floor(c[k]))
      throw InputError("fluid.cells[" + std::to_string(k) + "]", "expected a whole number of cells");
    out[k] = static_cast<int>(c[k]);
  }
  return out;
}

/// The kappa = (d_c/d_f)^3 every particle shares, for dem.coarse_contact_scaling: kappa
/// (one stiffness for all contacts needs one kappa).
double common_kappa(const std::vector<ParticleSpec>& particles) {
  const auto kappa = [](const ParticleSpec& p) { return std::pow(p.diameter / p.fine_diameter, 3); };
  const double k0 = kappa(particles.front());
  for (const ParticleSpec& p : particles)
    if (std::abs(kappa(p) - k0) > 1e-9 * k0)
      throw InputError("dem.coarse_contact_scaling",
                       "kappa needs one coarse ratio d_c/d_f for all particles; they have kappa " +
                           YAML::Node(k0).as<std::string>() + " and " + YAML::Node(kappa(p)).as<std::string>() +
                           " (use constant)");
  return k0;
}

/// What this machine has for a run [bytes]: MemAvailable of /proc/meminfo, else the
/// free physical pages (sysconf).
double available_memory() {
  std::ifstream f("/proc/meminfo");
  std::string key;
  double kib = 0.0;
  while (f >> key >> kib) {
    if (key == "MemAvailable:") return kib * 1024.0;
    f.ignore(256, '\n');
  }
  return static_cast<double>(sysconf(_SC_AVPHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

std::string gib(double bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return b;
}

/// Refuses a scene of `particles` particles and `cells` gas cells whose estimated memory
/// (MemoryEstimate) exceeds what this machine has, naming `particle_key` or fluid.cells,
/// whichever holds more of it. Checked before a fill is made, so that a 10^8-particle fill
/// is refused here and not by std::bad_alloc.
void check_memory(double particles, double cells, bool fluid, const std::string& particle_key) {
  const MemoryEstimate e = estimate_memory(particles, cells, fluid);
  const double have = available_memory();
  if (e.total() <= have) return;
  const bool by_cells = cells * (MemoryEstimate::kCoupler.per_cell + (fluid ? MemoryEstimate::kFluid.per_cell : 0.0)) >
                        particles * (MemoryEstimate::kCoupler.per_particle + MemoryEstimate::kDem.per_particle);
  char counts[160];
  std::snprintf(counts, sizeof counts, "%.0f particles and %.0f gas cells", particles, cells);
  throw InputError(by_cells ? "fluid.cells" : particle_key,
                   std::string(counts) + " need an estimated " + gib(e.total()) + " (coupler " + gib(e.coupler) +
                       ", dem_service " + gib(e.dem) + ", fluid_service " + gib(e.fluid) + "), more than the " +
                       gib(have) + " this machine has available (MemAvailable)");
}

/// particles.fill: N particles on a regular lattice in a region (PAPER.md §4: created on
/// a grid at the top of the box, then they fall), in lattice order.
void read_fill(SceneReader& r, Scene& s) {
  if (!r.has("particles.fill") && !r.describing()) return;
  const double d = r.number({"particles.fill.diameter", std::nullopt, 0.0, 10.0, true, "m", "simulated diameter d_c"});
  const double df = r.number({"particles.fill.fine_diameter", d, 0.0, 10.0, true, "m",
                              "diameter d_f each particle stands for (coarse grain; default: diameter)"});
  const double rho = r.number({"particles.fill.density", 1000.0, 0.0, 1e5, true, "kg/m^3", "particle density"});
  LatticeSpec spec;
  spec.count = static_cast<std::size_t>(r.integer({"particles.fill.count", std::nullopt, 1, 100'000'000, "number of particles"}));
  spec.lo = r.vec3({"particles.fill.region.lo", s.box_lo, -1e6, 1e6, "m", "lower corner of the lattice region (default: the box)"});
  spec.hi = r.vec3({"particles.fill.region.hi", s.box_hi, -1e6, 1e6, "m", "upper corner of the lattice region (default: the box)"});
  spec.spacing = r.number({"particles.fill.spacing", 1.1 * d, 0.0, 10.0, true, "m",
                           "lattice spacing (default 1.1 diameters); at least diameter + 2 jitter"});
  spec.jitter = r.number({"particles.fill.jitter", 0.02 * d, 0.0, 10.0, false, "m",
                          "largest random shift per axis, so the bed does not crystallise"});
  spec.seed = static_cast<std::uint64_t>(r.integer({"particles.fill.seed", 1, 0, 1LL << 53, "seed of the jitter"}));
  spec.fill = LatticeFill::kTopDown;  // the highest layers: particles start near the top
  const Vec3 v = r.vec3({"particles.fill.velocity", Vec3{}, -1e3, 1e3, "m/s", "initial velocity"});
  if (r.describing()) return;
  if (df > d * (1.0 + 1e-12)) throw InputError("particles.fill.fine_diameter", "must not exceed particles.fill.diameter");
  if (spec.spacing < d + 2.0 * spec.jitter)
    throw InputError("particles.fill.spacing", "must be at least diameter + 2 jitter so particles start apart");
  for (int k = 0; k < 3; ++k)
    if (!(spec.hi[k] > spec.lo[k]))
      throw InputError("particles.fill.region.hi", "must exceed particles.fill.region.lo in every component");
  check_memory(static_cast<double>(s.particles.size() + spec.count), cell_total(s.fluid.cells), s.needs_fluid(),
               "particles.fill.count");
  for (const Vec3& x : lattice_positions(spec, "particles.fill"))
    s.particles.push_back({d, df, rho, x, v, Vec3{}});
}

/// Reads a saved bed (bed.h5, written at the end of every run). Beds written before
/// angular velocities were saved start with their particles at rest in rotation.
std::vector<ParticleSpec> read_bed(const std::string& path) {
  const auto x = plumbing::read_dataset(path, "/particles/position", "particles.file");
  const auto v = plumbing::read_dataset(path, "/particles/velocity", "particles.file");
  const bool spins = plumbing::has_dataset(path, "/particles/angular_velocity");
  const auto w = spins ? plumbing::read_dataset(path, "/particles/angular_velocity", "particles.file") : plumbing::Dataset{};
  const auto r = plumbing::read_dataset(path, "/particles/radius", "particles.file");
  const auto df = plumbing::read_dataset(path, "/particles/fine_diameter", "particles.file");
  const auto rho = plumbing::read_dataset(path, "/particles/density", "particles.file");
  const std::size_t n = r.values.size();
  if (x.values.size() != 3 * n || v.values.size() != 3 * n || df.values.size() != n || rho.values.size() != n ||
      (spins && w.values.size() != 3 * n))
    throw InputError("particles.file", "'" + path + "': particle arrays of different lengths");
  auto vec = [](const plumbing::Dataset& d, std::size_t i) {
    return d.values.empty() ? Vec3{} : Vec3{d.values[3 * i], d.values[3 * i + 1], d.values[3 * i + 2]};
  };
  std::vector<ParticleSpec> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = {2.0 * r.values[i], df.values[i], rho.values[i], vec(x, i), vec(v, i), vec(w, i)};
  // The ranges of the same keys in a scene (particles.list[]); positions are checked
  // against the box later.
  auto bad = [&](std::size_t i, const char* what, double value, const char* allowed) {
    throw InputError("particles.file", "'" + path + "': particle " + std::to_string(i) + " has " + what + " " +
                                           YAML::Node(value).as<std::string>() + "; allowed " + allowed);
  };
  for (std::size_t i = 0; i < n; ++i) {
    const ParticleSpec& p = out[i];
    if (!(p.diameter > 0.0 && p.diameter <= 10.0)) bad(i, "radius", r.values[i], "(0, 5] m");
    if (!(p.fine_diameter > 0.0 && p.fine_diameter <= p.diameter * (1.0 + 1e-12)))
      bad(i, "fine_diameter", p.fine_diameter, "(0, its diameter]");
    if (!(p.density > 0.0 && p.density <= 1e5)) bad(i, "density", p.density, "(0, 1e5] kg/m^3");
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(p.position[k])) bad(i, "a position component", p.position[k], "finite numbers (m)");
      if (!std::isfinite(p.velocity[k])) bad(i, "a velocity component", p.velocity[k], "finite numbers (m/s)");
      if (!std::isfinite(p.angular_velocity[k]))
        bad(i, "an angular_velocity component", p.angular_velocity[k], "finite numbers (rad/s)");
    }
  }
  return out;
}

/// The dem.stiffness the saved bed at `path` was made with (its run's scene, the attribute
/// `scene` of bed.h5), or 0 when it does not say.
double saved_stiffness(const std::string& path) {
  try {
    const YAML::Node doc = YAML::Load(plumbing::read_attribute(path, "scene"));
    if (!doc.IsMap()) return 0.0;
    const YAML::Node k = doc["dem"] ? doc["dem"]["stiffness"] : YAML::Node();
    return k ? k.as<double>() : 1e4;  // the key's default, then and now
  } catch (const std::exception&) {
    return 0.0;
  }
}

/// The counts a run derives from the scene, checked before it starts: the coupling steps
/// (time is counted in 64-bit ticks, several per step) and the size of its largest message.
void check_counts(const Scene& s) {
  const double steps = s.run.duration / s.coupling.interval;
  if (!(steps <= kMaxCouplingSteps)) {
    char b[200];
    std::snprintf(b, sizeof b, "%g s gives %.3g coupling steps over run.duration = %g s; allowed at most %.0e steps",
                  s.coupling.interval, steps, s.run.duration, kMaxCouplingSteps);
    throw InputError("coupling.interval", b);
  }
  const std::uint64_t bytes = largest_message(s);
  if (bytes > static_cast<std::uint64_t>(plumbing::kWireLimitBytes))
    throw InputError(cell_total(s.fluid.cells) * 8.0 > 12.0 * static_cast<double>(s.particles.size()) ? "fluid.cells"
                                                                                                     : "particles",
                     "the largest message of this scene would hold " + std::to_string(bytes) +
                         " bytes; the wire format carries at most " + std::to_string(plumbing::kWireLimitBytes));
}

/// Reads every key. With `describe`, only collects the declarations.
Scene read(SceneReader& r) {
  Scene s;
  s.name = r.text({"name", "unnamed", {}, "short name of the scene"});
  s.description = r.text({"description", "", {}, "what the scene shows"});

  s.box_lo = r.vec3({"box.lo", std::nullopt, -1e6, 1e6, "m", "lower corner of the domain (walls and gas grid)"});
  s.box_hi = r.vec3({"box.hi", std::nullopt, -1e6, 1e6, "m", "upper corner of the domain"});
  for (int k = 0; k < 3 && !r.describing(); ++k)
    if (!(s.box_hi[k] > s.box_lo[k])) throw InputError("box.hi", "must exceed box.lo in every component");

  s.gas.density = r.number({"gas.density", 1.2, 0.0, 1e5, true, "kg/m^3", "gas density rho_g"});
  s.gas.viscosity = r.number({"gas.viscosity", 1.8e-5, 0.0, 1e3, true, "Pa s", "gas dynamic viscosity eta"});
  s.gas.velocity = r.vec3({"gas.velocity", Vec3{}, -1e3, 1e3, "m/s", "gas velocity of the `uniform` fluid model"});
  s.gas.inflow_velocity = r.number({"gas.inflow_velocity", 0.0, 0.0, 1e3, false, "m/s",
                                    "superficial gas velocity v0 through the base"});

  r.records("gas.inflow_schedule", 0, "inflow velocity against time, linear between points (replaces inflow_velocity)",
            [&](SceneReader& p, std::size_t i) {
              const double t = p.number({"time", std::nullopt, 0.0, 1e6, false, "s", "time of the point"});
              const double v = p.number({"velocity", std::nullopt, 0.0, 1e3, false, "m/s", "superficial inflow velocity"});
              if (!p.describing() && i > 0 && !(t > s.gas.inflow_schedule.back().first))
                throw InputError("gas.inflow_schedule[" + std::to_string(i) + "].time", "times must increase");
              s.gas.inflow_schedule.emplace_back(t, v);
            });
  s.fluid.model = r.text({"fluid.model", "none", {}, "fluid model offered by the fluid service (`uniform`, ...); `none`: DEM only"});
  s.fluid.cells = cell_counts(r);
  s.fluid.pressure_tolerance = r.number({"fluid.pressure_tolerance", 1e-8, 0.0, 1e-1, true, "",
                                         "relative residual of the pressure solve"});
  s.fluid.max_iterations = static_cast<int>(r.integer({"fluid.max_iterations", 1000, 1, 1000000,
                                                      "iteration limit of the pressure solve"}));
  s.fluid.convection = r.boolean({"fluid.convection", true, "momentum convection of the gas (model mac)"});
  s.fluid.implicit_exchange = r.boolean({"fluid.implicit_exchange", true,
                                         "implicit momentum exchange; false only to compare (unstable at the paper's step)"});
  auto wall = [&](const char* key, const char* doc) {
    return r.text({key, "no_slip", {"no_slip", "free_slip"}, doc}) == "free_slip" ? WallCondition::kFreeSlip
                                                                                  : WallCondition::kNoSlip;
  };
  s.fluid.wall_x = wall("fluid.wall_x", "gas condition on the walls at x = lo, hi (model mac)");
  s.fluid.wall_z = wall("fluid.wall_z", "gas condition on the walls at z = lo, hi (model mac)");
  s.fluid.preconditioner = r.text({"fluid.preconditioner", "multigrid", {"multigrid", "jacobi"},
                                   "preconditioner of the CG pressure solve (model mac)"}) == "jacobi"
                               ? Preconditioner::kJacobi
                               : Preconditioner::kMultigrid;
  s.fluid.options = r.text_map({"fluid.options", "options of a fluid model with no scene keys of its own, "
                                                 "passed to the fluid service as text (docs/PROTOCOL.md)"});
  s.fluid.threads = static_cast<int>(r.integer({"fluid.threads", 0, 0, 1024, "OpenMP threads of the fluid service (0: its default)"}));

  s.dem.gravity = r.vec3({"dem.gravity", Vec3{0.0, -9.81, 0.0}, -1e3, 1e3, "m/s^2", "gravitational acceleration"});
  s.dem.engine = r.text({"dem.engine", "native", {"native", "lammps"},
                         "the DEM program: native (dem_service) or lammps (dem_lammps: LAMMPS over MPI, "
                         "scripts/run --dem-ranks N; docs/ENGINES.md)"});
  s.dem.contact_law = r.text({"dem.contact_law", "linear_spring_dashpot", {},
                              "contact law, one the DEM service offers (checked at the handshake)"});
  s.dem.k_n = r.number({"dem.stiffness", 1e4, 0.0, 1e12, true, "N/m", "normal spring stiffness k_n"});
  s.dem.restitution = r.number({"dem.restitution", 0.5, 0.0, 1.0, true, "", "normal coefficient of restitution e"});
  s.dem.friction = r.number({"dem.friction", 0.1, 0.0, 10.0, false, "", "Coulomb friction coefficient mu"});
  s.dem.k_t_ratio = r.number({"dem.tangential_stiffness_ratio", 2.0 / 7.0, 0.0, 1.0, true, "",
                              "tangential stiffness k_t / k_n"});
  s.dem.damping_t_ratio = r.number({"dem.tangential_damping_ratio", 2.0 / 7.0, 0.0, 10.0, false, "",
                                    "tangential damping C_t / C_n (2/7: the normal damping ratio for k_t = 2/7 k_n)"});
  s.dem.skin = r.number({"dem.skin", 0.0, 0.0, 1.0, false, "m",
                         "neighbour-list skin; 0: the DEM's default (0.1 x the largest diameter)"});
  s.dem.rotation = r.boolean({"dem.rotation", true, "particles spin; false freezes every spin (blocks that slide)"});
  s.dem.time_step = r.number_or_auto({"dem.time_step", 0.0, 0.0, 1.0, false, "s",
                                      "DEM step; auto (or 0): time_step_fraction x contact time, fitted to the "
                                      "coupling interval (the DEM service checks it against its stable bound)"},
                                     true).value_or(0.0);
  s.dem.time_step_fraction = r.number({"dem.time_step_fraction", 0.05, 0.0, 0.2, true, "",
                                       "automatic DEM step as a fraction of the contact time t_c"});
  for (std::size_t f = 0; f < 6; ++f)
    s.dem.walls[f] = r.boolean({kWallKeys[f], true, "a planar wall on this box face (false: an open face, "
                                                    "through which particles leave the domain and are removed)"});
  s.dem.threads = static_cast<int>(r.integer({"dem.threads", 0, 0, 1024, "OpenMP threads of the DEM service (0: its default)"}));
  s.dem.options = r.text_map({"dem.options", "options of a DEM engine with no scene keys of its own, "
                                             "passed to the DEM service as text (docs/PROTOCOL.md)"});
  s.dem.kappa_scaled_contacts =
      r.text({"dem.coarse_contact_scaling", "constant", {"constant", "kappa"},
              "contacts of coarse grains: constant, dem.stiffness at every s (the paper's runs); kappa, "
              "k_n, k_t and C_n scaled by kappa = (d_c/d_f)^3, which every particle must share (PAPER.md §1)"}) ==
      "kappa";

  r.records("particles.list", 0, "particles placed one by one", [&](SceneReader& p, std::size_t i) {
    ParticleSpec ps;
    ps.diameter = p.number({"diameter", std::nullopt, 0.0, 10.0, true, "m", "simulated diameter d_c"});
    ps.fine_diameter = p.number({"fine_diameter", ps.diameter, 0.0, 10.0, true, "m",
                                 "diameter d_f the particle stands for (coarse grain; default: diameter)"});
    ps.density = p.number({"density", 1000.0, 0.0, 1e5, true, "kg/m^3", "particle density rho_s"});
    ps.position = p.vec3({"position", std::nullopt, -1e6, 1e6, "m", "initial centre"});
    ps.velocity = p.vec3({"velocity", Vec3{}, -1e3, 1e3, "m/s", "initial velocity"});
    const std::string at = "particles.list[" + std::to_string(i) + "]";
    if (p.describing()) return;
    if (ps.fine_diameter > ps.diameter * (1.0 + 1e-12))
      throw InputError(at + ".fine_diameter", "must not exceed diameter (" + YAML::Node(ps.diameter).as<std::string>() + " m)");
    s.particles.push_back(ps);
  });

  read_fill(r, s);
  s.particles_file = r.text({"particles.file", "", {}, "a saved bed (bed.h5 of an earlier run) to start from, instead of list and fill"});
  const double file_fine = r.number({"particles.file_fine_diameter", 0.0, 0.0, 10.0, false, "m",
                                     "diameter d_f every particle of the saved bed stands for (coarse grain); 0: as saved"});
  if (!r.describing()) {
    if (!s.particles_file.empty()) {
      if (!s.particles.empty())
        throw InputError("particles.file", "give either a saved bed or particles.list / particles.fill, not both");
      s.particles = read_bed(s.particles_file);
      s.saved_bed_stiffness = saved_stiffness(s.particles_file);
      for (std::size_t i = 0; i < s.particles.size() && file_fine > 0.0; ++i) {
        if (file_fine > s.particles[i].diameter * (1.0 + 1e-12))
          throw InputError("particles.file_fine_diameter", "exceeds the saved particles' diameter");
        s.particles[i].fine_diameter = file_fine;
      }
    }
    if (s.particles.empty())
      throw InputError("particles", "no particles: give particles.list, particles.fill or particles.file");
    check_memory(static_cast<double>(s.particles.size()), cell_total(s.fluid.cells), s.needs_fluid(),
                 !s.particles_file.empty() ? "particles.file" : r.has("particles.fill") ? "particles.fill.count"
                                                                                        : "particles.list");
    if (s.dem.kappa_scaled_contacts) s.dem.kappa = common_kappa(s.particles);
    const std::size_t listed = s.particles_file.empty() ? r.count("particles.list") : 0;
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      const ParticleSpec& ps = s.particles[i];
      // A saved bed's particles may press into the walls by their contact overlap: only
      // their centres must be inside. New particles must fit entirely.
      const double margin = s.particles_file.empty() ? 0.5 * ps.diameter : 0.0;
      for (int k = 0; k < 3; ++k)
        if (ps.position[k] - margin < s.box_lo[k] || ps.position[k] + margin > s.box_hi[k])
          throw InputError(!s.particles_file.empty() ? "particles.file"
                           : i < listed ? "particles.list[" + std::to_string(i) + "].position"
                                        : "particles.fill.region",
                           "particle " + std::to_string(i) + " does not fit inside box.lo .. box.hi");
    }
  }

  const std::optional<double> interval = r.number_or_auto(
      {"coupling.interval", std::nullopt, 0.0, 1.0, true, "s",
       "coupling step = fluid step, a whole number of DEM steps; auto: chosen at the start from the stability "
       "criteria (docs/STABILITY.md) below coupling.max_interval, and halved or restored during the run as the "
       "gas CFL and the particle travel grow or fall"},
      true);
  s.coupling.max_interval = r.number({"coupling.max_interval", 4e-3, 0.0, 1.0, true, "s",
                                      "the longest interval `auto` chooses; the shortest is 1/16 of it"});
  s.coupling.adaptive = !interval.has_value();
  s.coupling.interval = interval.value_or(s.coupling.max_interval);
  if (s.coupling.adaptive && s.dem.time_step > 0.0 && !r.describing()) {
    // A given DEM step: the longest interval of whole multiples of 2^levels steps.
    const double block = s.dem.time_step * static_cast<double>(1 << kIntervalLevels);
    const double blocks = std::floor(s.coupling.max_interval / block * (1.0 + 1e-12));
    if (blocks < 1.0)
      throw InputError("coupling.max_interval", "must hold at least " + std::to_string(1 << kIntervalLevels) +
                                                    " DEM steps (dem.time_step = " + std::to_string(s.dem.time_step) +
                                                    " s) for coupling.interval: auto");
    s.coupling.interval = blocks * block;
  }
  s.coupling.drag_law = r.text({"coupling.drag_law", "single_sphere_dalla_valle",
                                coupling::drag_laws().names(), "drag law"});
  // dem_only is not a choice: a scene without gas gets it.
  std::vector<std::string> scheme_names = coupling_schemes().names();
  std::erase(scheme_names, "dem_only");
  s.coupling.scheme = r.text({"coupling.scheme", "serial", scheme_names,
                              "serial: gas first, then particles with the new gas; parallel: both at once on lagged data"});
  s.coupling.linearised_drag = r.boolean({"coupling.linearised_drag", false,
                                          "send beta_i and u_i so the DEM re-evaluates the drag beta_i (u_i - v) at every substep"});
  std::vector<std::string> schemes = coupling::porosity_schemes().names();
  schemes.insert(schemes.begin(), "auto");
  s.coupling.porosity_scheme = r.text({"coupling.porosity_scheme", "auto", schemes,
                                       "particles to porosity; auto: smoothed for grains above 0.4 cells, else centre"});
  s.coupling.smoothing_length = r.number({"coupling.smoothing_length", 0.0, 0.0, 1e3, false, "m",
                                          "kernel length of the smoothed scheme; 0: 2.5 particle diameters"});
  s.coupling.porosity_floor = r.number({"coupling.porosity_floor", 0.1, 0.0, 1.0, true, "",
                                        "lower bound of the mapped porosity; every cell it acts on is counted"});

  s.run.duration = r.number({"run.duration", std::nullopt, 0.0, 1e6, true, "s", "simulated time"});
  s.run.step_timeout = r.number({"run.step_timeout", 120.0, 0.0, 1e5, true, "s",
                                 "upper bound of the wait for a service's answer: each answer's deadline is max(3.5 s (the link's heartbeat bound and 0.5 s), 10 x that service's longest step so far), this until it has answered one step"});
  s.run.connect_timeout = r.number({"run.connect_timeout", 30.0, 0.0, 1e5, true, "s",
                                    "longest wait for the services to connect"});
  s.run.checkpoint_interval = r.number(
      {"run.checkpoint_interval", 0.0, 0.0, 1e6, false, "s",
       "simulated time between checkpoints (checkpoint.h5 in the run directory; also written on SIGINT and "
       "SIGTERM and at the end); 0: only on SIGINT and SIGTERM"});

  s.run.settle_speed = r.number({"run.settle_speed", 0.0, 0.0, 1e3, false, "m/s",
                                 "stop once the rms particle speed (mass-weighted, translation only) is below this; 0: run the whole duration"});
  s.run.settle_min_time = r.number({"run.settle_min_time", 0.0, 0.0, 1e6, false, "s",
                                    "do not stop for settling before this time"});

  Scene::Run::StopWhen& stop = s.run.stop_when;
  if (r.has("run.stop_when") || r.describing()) {
    stop.tolerance = r.number({"run.stop_when.tolerance", 0.01, 0.0, 1.0, true, "",
                               "stop once every series' mean is known to this relative standard error, or changed "
                               "by less over the window (a steady bed); run.duration is then the longest run"});
    stop.min_time = r.number({"run.stop_when.min_time", 0.05, 0.0, 1e6, false, "s", "never stop before this time"});
    stop.window = r.number({"run.stop_when.window", 0.1, 0.0, 1e6, true, "s",
                            "the window of the steady test: its range, and its drift carried on to run.duration, "
                            "against the tolerance"});
    stop.series = r.texts({"run.stop_when.series", std::vector<std::string>{"bed_pressure_gradient"},
                           BedSeries::names(), "the series that must be known"});
    stop.enabled = !r.describing();
    if (stop.enabled && !s.needs_fluid())
      throw InputError("run.stop_when", "the series it watches are the gas's and the bed's: give a fluid.model");
  }

  Scene::Run::Skip& skip = s.run.skip;
  skip.sleep = r.boolean({"run.skip.sleep", false,
                          "a particle that stays quiescent sleeps (held at rest, not integrated, its contacts "
                          "with sleeping particles held) until the force on it moves"});
  skip.sleep_speed = r.number({"run.skip.sleep_speed", 1e-3, 0.0, 1e3, false, "m/s",
                               "quiescent: speed and rim speed |w| r below this (for a grain touching one wall "
                               "and no other grain, its spin about the wall's normal is not counted: nothing damps it) ..."});
  skip.sleep_force = r.number({"run.skip.sleep_force", 0.02, 0.0, 1e3, false, "",
                               "... and the net force on the particle below this fraction of its weight ..."});
  skip.sleep_time = r.number({"run.skip.sleep_time", 5e-3, 0.0, 1e6, false, "s",
                              "... at every look (four in the shortest contact time) for this long; then it sleeps"});
  skip.sleep_batch = r.number({"run.skip.sleep_batch", 0.2, 0.0, 1.0, false, "",
                               "while none sleeps, the quiescent particles fall asleep only once they are at least "
                               "this fraction of all (0: any number): a few sleepers would put a moving bed on the "
                               "slower passes for sleepers"});
  skip.steady_gas = r.boolean({"run.skip.steady_gas", false,
                               "no fluid step while the gas has stopped changing and the bed hardly moves "
                               "(a partial DEM answer, the porosity within run.skip.gas_tolerance)"});
  skip.gas_tolerance = r.number({"run.skip.gas_tolerance", 1e-5, 0.0, 1.0, true, "",
                                 "the gas counts as steady when a solved step changed the gas velocity and pressure "
                                 "gradient interpolated at every particle by less than this fraction of the "
                                 "largest at a particle"});
  skip.gas_max_hold = r.number({"run.skip.gas_max_hold", 0.05, 0.0, 1e6, true, "s",
                                "longest hold of the gas before one step is solved again to check it"});
  skip.quiet_steps = r.boolean({"run.skip.quiet_steps", true,
                                "with run.skip.sleep and run.skip.steady_gas: a coupling step in which nothing can "
                                "change (every particle asleep, the gas held and still holding) sends the services "
                                "no message; they are advanced over such steps at once before the next step that "
                                "needs them. The results are the same bits either way"});
  skip.wake_force = r.number({"run.skip.wake_force", 0.01, 0.0, 1e3, false, "",
                              "a sleeping particle wakes, with those it touches, when its gas force moves by this fraction of its weight or its contact force by this fraction of its load"});

  s.measure.probe_low = r.number({"measure.probe_low", 0.02, -1e6, 1e6, false, "m",
                                  "height of the lower pressure probe of the bed pressure gradient"});
  s.measure.probe_high = r.number({"measure.probe_high", 0.12, -1e6, 1e6, false, "m",
                                   "height of the upper pressure probe"});
  if (!r.describing() && !(s.measure.probe_high > s.measure.probe_low))
    throw InputError("measure.probe_high", "must be above measure.probe_low");

  s.output.frame_interval = r.number({"output.frame_interval", 0.1, 0.0, 1e6, true, "s",
                                      "simulated time between frames in run.h5"});
  for (double id : r.numbers({"output.track", std::vector<double>{}, 0, 1e12, 0, 1000, "",
                              "particle ids written as position and velocity series"}))
    s.output.track.push_back(static_cast<long long>(id));
  for (std::size_t k = 0; k < s.output.track.size(); ++k)
    if (!s.particles.empty() && static_cast<std::size_t>(s.output.track[k]) >= s.particles.size())
      throw InputError("output.track[" + std::to_string(k) + "]",
                       "particle id " + std::to_string(s.output.track[k]) + " does not exist (there are " +
                           std::to_string(s.particles.size()) + ")");

  if (r.describing()) return s;
  check_counts(s);
  return s;
}

}  // namespace

const std::vector<std::string>& result_free_keys() {
  static const std::vector<std::string> keys{"dem.threads", "fluid.threads", "run.checkpoint_interval",
                                             "run.step_timeout", "run.connect_timeout", "run.skip.quiet_steps"};
  return keys;
}

const std::vector<std::string>& resume_free_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = result_free_keys();
    k.insert(k.begin(), "run.duration");
    return k;
  }();
  return keys;
}

namespace {

// The hex digest of the scene `doc` without `keys` (dotted paths: section.key,
// section.group.key, ...). A group the removal leaves empty goes too; a section stays.
std::string hash_without(const YAML::Node& doc, const std::vector<std::string>& keys) {
  YAML::Node fixed = YAML::Clone(doc);
  for (const std::string& key : keys) {
    std::vector<std::string> parts;
    for (std::size_t from = 0;;) {
      const auto dot = key.find('.', from);
      parts.push_back(key.substr(from, dot - from));
      if (dot == std::string::npos) break;
      from = dot + 1;
    }
    std::vector<YAML::Node> path{fixed};  // the maps from the document down to the key's
    for (std::size_t k = 0; k + 1 < parts.size() && path.back().IsMap(); ++k) path.push_back(path.back()[parts[k]]);
    if (path.size() != parts.size() || !path.back().IsMap()) continue;
    path.back().remove(parts.back());
    for (std::size_t k = path.size() - 1; k >= 2 && path[k].size() == 0; --k) path[k - 1].remove(parts[k - 1]);
  }
  YAML::Emitter out;
  out << fixed;
  return fnv1a_hex(out.c_str());
}

}  // namespace

Scene read_scene(const YAML::Node& doc) {
  SceneReader r(doc);
  Scene s = read(r);
  r.reject_unknown();
  YAML::Emitter out;
  out << doc;
  s.text = out.c_str();
  s.hash = fnv1a_hex(s.text);
  s.result_hash = hash_without(doc, result_free_keys());
  s.resume_hash = hash_without(doc, resume_free_keys());
  return s;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& sets) {
  std::ifstream f(path);
  if (!f) throw InputError("scene", "cannot read '" + path + "'");
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InputError("scene", "'" + path + "' is not valid YAML: " + e.what());
  }
  return read_scene(SceneReader::with_overrides(doc, sets));
}

coupling::StopRule stop_rule(const Scene& s) {
  const Scene::Run::StopWhen& w = s.run.stop_when;
  return {w.tolerance, w.min_time, w.window, s.run.duration};
}

double cell_total(const std::array<int, 3>& cells) {
  return static_cast<double>(cells[0]) * cells[1] * cells[2];
}

MemoryEstimate estimate_memory(double particles, double cells, bool fluid) {
  MemoryEstimate e;
  e.coupler = MemoryEstimate::kFixed + particles * MemoryEstimate::kCoupler.per_particle +
              cells * MemoryEstimate::kCoupler.per_cell;
  e.dem = MemoryEstimate::kFixed + particles * MemoryEstimate::kDem.per_particle;
  e.fluid = fluid ? MemoryEstimate::kFixed + cells * MemoryEstimate::kFluid.per_cell : 0.0;
  return e;
}

std::uint64_t largest_message(const Scene& s) {
  return plumbing::largest_message_bytes(s.particles.size(), static_cast<std::uint64_t>(cell_total(s.fluid.cells)),
                                         2 * s.gas.inflow_schedule.size());
}

std::vector<plumbing::Declaration> scene_declarations() {
  SceneReader r(YAML::Node(), true);
  read(r);
  return r.declarations();
}

}  // namespace cgc::coupler
