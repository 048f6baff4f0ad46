#include "coupling/forces.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "core/error.hpp"
#include "core/sphere.hpp"
#include "coupling/coarse_grain.hpp"

namespace cgc::coupling {
namespace {

constexpr std::size_t kComp = 4;  // sum W beta, sum W beta v (x, y, z)

}  // namespace

ForceModel::ParticleGas ForceModel::particle_gas(const ParticleSet& particles, std::size_t q, const double* eps_cell,
                                                 const Vec3* u_cell) {
  const Stencil s = interp_.stencil(particles.positions[q]);
  const Vec3 u = Interpolator::at(s, u_cell);
  // Weights sum to 1 only to an ulp, so a cell field of 1 can interpolate to 1 + 1e-16;
  // this removes that round-off (it is no physical limiter: eps_cell <= 1 already).
  const double eps = std::min(Interpolator::at(s, eps_cell), 1.0);
  const double beta = coarse_beta(law_, particles.coarse_grain(q), eps, norm(u - particles.velocities[q]), gas_);
  exchange_.particle_beta[q] = beta;
  exchange_.particle_porosity[q] = eps;
  exchange_.particle_gas_velocity[q] = u;
  return {s, beta, !(eps > 0.0 && eps <= 1.0 + 1e-12) || !std::isfinite(beta) || beta < 0.0};
}

[[noreturn]] void ForceModel::bad_beta(std::size_t q) const {
  std::ostringstream s;
  s << "drag law gave beta_p = " << exchange_.particle_beta[q] << " kg/s for particle " << q << " at porosity "
    << exchange_.particle_porosity[q] << " (needs 0 < eps <= 1 and a finite beta >= 0)";
  throw RunError(s.str());
}

void ForceModel::clear(std::size_t q) {
  exchange_.particle_beta[q] = 0.0;
  exchange_.particle_porosity[q] = 1.0;
  exchange_.particle_gas_velocity[q] = Vec3{};
  forces_.drag[q] = forces_.pressure[q] = forces_.total[q] = forces_.gas_velocity[q] = Vec3{};
  forces_.beta[q] = 0.0;
}

Vec3 ForceModel::store_force(const ParticleSet& particles, std::size_t q, double beta, const Vec3& u, const Vec3& gp) {
  const Vec3 fd = beta * (u - particles.velocities[q]);
  const Vec3 fp = -sphere_volume(particles.radii[q]) * (gp + hydrostatic_);
  forces_.drag[q] = fd;
  forces_.pressure[q] = fp;
  forces_.total[q] = fd + fp;
  forces_.beta[q] = beta;
  forces_.gas_velocity[q] = u;
  return fd;
}

ForceModel::ForceModel(const Grid& grid, const DragLaw& law, const GasProps& gas, const Vec3& gravity)
    : grid_(grid),
      interp_(grid),
      law_(law),
      gas_(gas),
      gravity_(gravity),
      hydrostatic_(gas.density * gravity),
      sum_(grid.cells(), kComp) {
  CGC_ASSERT(law.beta_p != nullptr, "ForceModel needs a drag law");
  if (!(gas.density > 0.0) || !std::isfinite(gas.density))
    throw InputError("gas.density", "must be > 0 [kg/m^3]");
  if (!(gas.viscosity > 0.0) || !std::isfinite(gas.viscosity))
    throw InputError("gas.viscosity", "must be > 0 [Pa s]");
  packed_.assign(grid.cells() * kComp, 0.0);
  chunk_drag_.assign(sum_.chunks() * 4, 0.0);
  exchange_.beta.assign(grid.cells(), 0.0);
  exchange_.solid_velocity.assign(grid.cells(), Vec3{});
}

void ForceModel::resize(std::size_t n) {
  exchange_.particle_beta.resize(n);
  exchange_.particle_porosity.resize(n);
  exchange_.particle_gas_velocity.resize(n);
  forces_.drag.resize(n);
  forces_.pressure.resize(n);
  forces_.total.resize(n);
  forces_.beta.resize(n);
  forces_.gas_velocity.resize(n);
}

const Exchange& ForceModel::exchange(const ParticleSet& particles, const CellFields& cells,
                                     std::span<const Vec3> gas_velocity) {
  check_particles(particles, grid_.lo, grid_.hi);
  CGC_ASSERT(cells.porosity.size() == grid_.cells(), "CellFields do not match the grid");
  CGC_ASSERT(gas_velocity.size() == grid_.cells(), "gas velocity does not match the grid");
  const std::size_t n = particles.size();
  resize(n);
  sum_.clear();
  const double* eps_cell = cells.porosity.data();
  const Vec3* u_cell = gas_velocity.data();
  const auto chunks = static_cast<std::int64_t>(sum_.chunks());
  std::int64_t first_bad = -1;
#pragma omp parallel for schedule(static) reduction(max : first_bad) \
    if (static_cast<std::int64_t>(n) >= kParallelMinParticles)
  for (std::int64_t kk = 0; kk < chunks; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    double* buf = sum_.chunk(k);
    const auto [first, last] = sum_.range(k, n);
    for (std::size_t q = first; q < last; ++q) {
      if (particles.gone(q)) {
        clear(q);
        continue;
      }
      const ParticleGas g = particle_gas(particles, q, eps_cell, u_cell);
      if (g.bad) first_bad = std::max(first_bad, static_cast<std::int64_t>(q));
      const Stencil& s = g.stencil;
      const double beta = g.beta;
      const Vec3& v = particles.velocities[q];
      for (std::size_t c = 0; c < 8; ++c) {
        const double wb = s.weight[c] * beta;
        double* dst = buf + static_cast<std::size_t>(s.cell[c]) * kComp;
        dst[0] += wb;
        dst[1] += wb * v.x;
        dst[2] += wb * v.y;
        dst[3] += wb * v.z;
      }
    }
  }
  if (first_bad >= 0) bad_beta(static_cast<std::size_t>(first_bad));
  sum_.reduce(packed_);
  const double inv_vcell = 1.0 / grid_.cell_volume();
  const auto ncell = static_cast<std::int64_t>(grid_.cells());
#pragma omp parallel for schedule(static) if (ncell >= kParallelMinValues)
  for (std::int64_t ci = 0; ci < ncell; ++ci) {
    const auto c = static_cast<std::size_t>(ci);
    const double* f = &packed_[c * kComp];
    exchange_.beta[c] = f[0] * inv_vcell;
    exchange_.solid_velocity[c] = f[0] > 0.0 ? Vec3{f[1] / f[0], f[2] / f[0], f[3] / f[0]} : Vec3{};
  }
  volume_residual_ = cells.volume_residual;
  return exchange_;
}

const ParticleForces& ForceModel::refresh(const ParticleSet& particles, std::span<const std::uint32_t> changed,
                                          const CellFields& cells, const GasFields& gas) {
  check_particles(particles, grid_.lo, grid_.hi, changed);
  CGC_ASSERT(exchange_.particle_beta.size() == particles.size(), "refresh() needs exchange() with the same particles first");
  for (std::uint32_t q : changed) {
    if (particles.gone(q)) {
      clear(q);
      continue;
    }
    const ParticleGas g = particle_gas(particles, q, cells.porosity.data(), gas.velocity.data());
    if (g.bad) bad_beta(q);
    store_force(particles, q, g.beta, exchange_.particle_gas_velocity[q],
                Interpolator::at(g.stencil, gas.pressure_gradient.data()));
  }
  return forces_;
}

const ParticleForces& ForceModel::forces(const ParticleSet& particles, const GasFields& gas,
                                         DragUpdate update) {
  check_particles(particles, grid_.lo, grid_.hi);
  const std::size_t n = particles.size();
  CGC_ASSERT(exchange_.particle_beta.size() == n, "forces() needs exchange() with the same particles first");
  CGC_ASSERT(gas.velocity.size() == grid_.cells() && gas.pressure_gradient.size() == grid_.cells(),
             "gas fields do not match the grid");
  const Vec3* u_cell = gas.velocity.data();
  const Vec3* gp_cell = gas.pressure_gradient.data();
  const auto chunks = static_cast<std::int64_t>(sum_.chunks());
#pragma omp parallel for schedule(static) if (static_cast<std::int64_t>(n) >= kParallelMinParticles)
  for (std::int64_t kk = 0; kk < chunks; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    const auto [first, last] = sum_.range(k, n);
    Vec3 drag_sum{};
    double scale = 0.0;
    for (std::size_t q = first; q < last; ++q) {
      if (particles.gone(q)) {
        clear(q);
        continue;
      }
      const Stencil s = interp_.stencil(particles.positions[q]);
      const Vec3 u = Interpolator::at(s, u_cell), gp = Interpolator::at(s, gp_cell);
      const Vec3& v = particles.velocities[q];
      double beta = exchange_.particle_beta[q];
      if (update == DragUpdate::kReevaluate)
        beta = coarse_beta(law_, particles.coarse_grain(q), exchange_.particle_porosity[q], norm(u - v), gas_);
      const Vec3 fd = store_force(particles, q, beta, u, gp);
      drag_sum += fd;
      scale += beta * (norm(u) + norm(v));
    }
    chunk_drag_[4 * k + 0] = drag_sum.x;
    chunk_drag_[4 * k + 1] = drag_sum.y;
    chunk_drag_[4 * k + 2] = drag_sum.z;
    chunk_drag_[4 * k + 3] = scale;
  }
  Vec3 drag{};
  double scale = 0.0;
  for (std::size_t k = 0; k < sum_.chunks(); ++k) {
    drag += Vec3{chunk_drag_[4 * k], chunk_drag_[4 * k + 1], chunk_drag_[4 * k + 2]};
    scale += chunk_drag_[4 * k + 3];
  }
  // Force on the gas as the gas solver sees it: beta_c V_cell (us_c - u_c), fixed cell order.
  const double vcell = grid_.cell_volume();
  Vec3 gas_side{};
  for (std::size_t c = 0; c < grid_.cells(); ++c) {
    const double b = exchange_.beta[c] * vcell;
    if (b != 0.0) gas_side += b * (exchange_.solid_velocity[c] - u_cell[c]);
  }
  conservation_.particle_drag = drag;
  conservation_.gas_exchange = gas_side;
  conservation_.momentum_residual = scale > 0.0 ? norm(drag + gas_side) / scale : norm(drag + gas_side);
  conservation_.volume_residual = volume_residual_;
  return forces_;
}

template <typename IO, typename F>
void ForceModel::image(IO& io, F& f) {
  io.sized(f.grid_.cells(), "cell exchange", f.exchange_.beta, f.exchange_.solid_velocity);
  io.item(f.exchange_.particle_beta);
  const std::size_t n = f.exchange_.particle_beta.size();
  io.sized(n, "particle exchange", f.exchange_.particle_porosity, f.exchange_.particle_gas_velocity);
  io.item(f.forces_.total);  // empty before the first forces()
  io.sized(f.forces_.total.size(), "particle forces", f.forces_.drag, f.forces_.pressure, f.forces_.gas_velocity,
           f.forces_.beta);
  io.item(f.conservation_, f.volume_residual_);
}

void ForceModel::save(ByteWriter& out) const { image(out, *this); }

void ForceModel::load(ByteReader& in) {
  image(in, *this);
  if (!(forces_.total.empty() || forces_.total.size() == exchange_.particle_beta.size()))
    throw RunError(in.what() + ": forces of another size");
}

}  // namespace cgc::coupling
