// cgc_window: one timed window of dem_core (dem::Solver) on a bed read from a LAMMPS data
// file, the cgcosim side of bench/dem/peers/run (which compares it with LIGGGHTS and
// LAMMPS on the same file).
//
//   cgc_window BED.data [--threads N] [--warmup W] [--steps S] [--dt DT] [--dump FILE]
//
// BED.data is the file bench/dem/peers/run writes (atom_style sphere: an "Atoms" section
// of "id type diameter density x y z" and a "Velocities" section of "id vx vy vz wx wy wz");
// its title line names the walls' box as "walls XLO YLO ZLO XHI YHI ZHI" (the data file's
// own box is a little larger, for the peers' fixed boundaries). The model is dem_core's
// default (solver.hpp ContactParams: k_n = 1e4 N/m, e = 0.5, mu = 0.1, k_t = 2/7 k_n,
// C_t = 2/7 C_n), gravity -9.81 in y, walls on all six faces, skin 0.1 x the diameter
// (Params::skin = 0), and the step cgcosim picks (choose_time_step: t_c / 20 fitted to a
// whole number of steps per 1 ms coupling interval) unless --dt is given.
//
// It runs W warm-up steps (default 1000), then S timed steps (default 3000; the clock
// covers Solver::advance(S) only), and prints key=value lines: particle_steps_per_s, the
// window's wall time, mean contacts per particle (pair contacts counted for both grains,
// walls excluded: Diagnostics::mean_contacts), kinetic energy (translation + rotation),
// elastic energy, largest overlap, neighbour builds. --dump writes the end state as
// "id x y z vx vy vz wx wy wz" lines (ids of the data file), for the run script's
// cross-code check.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/solver.hpp"

namespace {

using cgc::Vec3;
using cgc::dem::Particle;

struct Bed {
  Vec3 lo, hi;                  // walls [m]
  std::vector<Particle> grains;  // by data-file id - 1
};

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "cgc_window: %s\n", what.c_str());
  std::exit(2);
}

// Reads the data file written by bench/dem/peers/run (see the header).
Bed read_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail("cannot open " + path);
  Bed bed;
  std::string line;
  std::getline(in, line);
  {
    const std::size_t at = line.find("walls");
    if (at == std::string::npos) fail(path + ": the title line does not name the walls");
    std::istringstream t(line.substr(at + 5));
    if (!(t >> bed.lo.x >> bed.lo.y >> bed.lo.z >> bed.hi.x >> bed.hi.y >> bed.hi.z))
      fail(path + ": bad walls on the title line");
  }
  long n = -1;
  bool have_vel = false;
  while (std::getline(in, line)) {
    std::istringstream t(line);
    std::string first, second;
    if (!(t >> first)) continue;
    if (t >> second && second == "atoms") {
      n = std::stol(first);
      bed.grains.assign(static_cast<std::size_t>(n), Particle{});
      continue;
    }
    if (first == "Atoms" || first == "Velocities") {
      if (n <= 0) fail(path + ": section before the atom count");
      const bool atoms = first == "Atoms";
      long read = 0;
      while (read < n && std::getline(in, line)) {
        std::istringstream r(line);
        long id;
        if (!(r >> id)) continue;  // blank line after the section name
        if (id < 1 || id > n) fail(path + ": atom id out of range: " + line);
        Particle& p = bed.grains[static_cast<std::size_t>(id - 1)];
        bool ok;
        if (atoms) {
          int type;
          double diameter;
          ok = static_cast<bool>(r >> type >> diameter >> p.density >> p.position.x >>
                                 p.position.y >> p.position.z);
          p.radius = 0.5 * diameter;
        } else {
          ok = static_cast<bool>(r >> p.velocity.x >> p.velocity.y >> p.velocity.z >>
                                 p.angular_velocity.x >> p.angular_velocity.y >>
                                 p.angular_velocity.z);
        }
        if (!ok) fail(path + ": bad line: " + line);
        ++read;
      }
      if (read != n) fail(path + ": short " + first + " section");
      if (!atoms) have_vel = true;
    }
  }
  if (n <= 0 || bed.grains.front().radius <= 0.0) fail(path + ": no Atoms section");
  if (!have_vel) std::fprintf(stderr, "cgc_window: %s has no Velocities: starting at rest\n", path.c_str());
  return bed;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) fail("usage: cgc_window BED.data [--threads N] [--warmup W] [--steps S] [--dt DT] [--dump FILE]");
  const std::string path = argv[1];
  int threads = 1;
  long warmup = 1000, steps = 3000;
  double dt = 0.0;
  std::string dump;
  for (int k = 2; k < argc; ++k) {
    const std::string a = argv[k];
    if (k + 1 >= argc) fail("missing value after " + a);
    const char* v = argv[++k];
    if (a == "--threads") threads = std::atoi(v);
    else if (a == "--warmup") warmup = std::atol(v);
    else if (a == "--steps") steps = std::atol(v);
    else if (a == "--dt") dt = std::atof(v);
    else if (a == "--dump") dump = v;
    else fail("unknown option " + a);
  }
  if (threads < 1 || warmup < 0 || steps < 1) fail("bad --threads, --warmup or --steps");

  const Bed bed = read_data(path);
  cgc::dem::Params params;  // the model of the header: dem_core's defaults
  params.walls.lo = bed.lo;
  params.walls.hi = bed.hi;
  params.threads = threads;
  const cgc::dem::StepChoice choice =
      cgc::dem::choose_time_step(params, bed.grains, 1.0e-3, 0.0, 0.05);
  params.dt = dt > 0.0 ? dt : choice.dt;

  try {
    cgc::dem::Solver s(params, bed.grains);
    const auto t0 = std::chrono::steady_clock::now();
    s.advance(warmup);
    const auto t1 = std::chrono::steady_clock::now();
    const std::size_t builds0 = s.neighbour_builds();
    s.advance(steps);
    const auto t2 = std::chrono::steady_clock::now();
    const double warm_s = std::chrono::duration<double>(t1 - t0).count();
    const double window_s = std::chrono::duration<double>(t2 - t1).count();
    const cgc::dem::Diagnostics d = s.diagnostics();
    const double n = static_cast<double>(s.size());
    std::printf("particles=%zu\n", s.size());
    std::printf("threads=%d\n", threads);
    std::printf("omp_max_threads=%d\n", omp_get_max_threads());
    std::printf("dt=%.17g\n", params.dt);
    std::printf("auto_dt=%.17g\n", choice.dt);
    std::printf("contact_time=%.17g\n", choice.contact_time);
    std::printf("skin=%.17g\n", s.params().skin);
    std::printf("warmup_steps=%ld\nwarmup_s=%.6f\n", warmup, warm_s);
    std::printf("window_steps=%ld\nwindow_s=%.6f\n", steps, window_s);
    std::printf("particle_steps_per_s=%.6e\n", n * static_cast<double>(steps) / window_s);
    std::printf("neighbour_builds_in_window=%zu\n", s.neighbour_builds() - builds0);
    std::printf("mean_contacts=%.10g\n", d.mean_contacts);
    std::printf("kinetic_energy=%.10g\n", d.kinetic_energy);
    std::printf("elastic_energy=%.10g\n", d.elastic_energy);
    std::printf("max_overlap_ratio=%.10g\n", d.max_overlap_ratio);
    if (!dump.empty()) {
      std::FILE* f = std::fopen(dump.c_str(), "w");
      if (!f) fail("cannot write " + dump);
      const std::vector<Vec3> x = s.positions(), v = s.velocities(), w = s.angular_velocities();
      for (std::size_t i = 0; i < x.size(); ++i)
        std::fprintf(f, "%zu %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", i + 1,
                     x[i].x, x[i].y, x[i].z, v[i].x, v[i].y, v[i].z, w[i].x, w[i].y, w[i].z);
      std::fclose(f);
    }
  } catch (const std::exception& e) {
    fail(e.what());
  }
  return 0;
}
