#include "service.hpp"

#include <omp.h>

#include <cmath>
#include <limits>

#include "core/bytes.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "plumbing/arrays.hpp"
#include "plumbing/transport.hpp"

namespace cgc::fluid_service {

namespace wire = cgcosim::wire;
using plumbing::Envelope;

std::string FluidService::program() const { return "fluid_service 0.1.0"; }

std::vector<std::string> FluidService::capabilities() const {
  std::vector<std::string> out;
  for (const std::string& name : fluid::models().names()) out.push_back("model:" + name);
  return out;
}

void FluidService::setup(const wire::Setup& s, plumbing::Reply& answer) {
  if (!s.has_fluid()) throw RunError("Setup for fluid_service carries no FluidSetup");
  const wire::FluidSetup& f = s.fluid();
  if (f.threads() > 0) omp_set_num_threads(f.threads());
  if (f.nx() < 1 || f.ny() < 1 || f.nz() < 1) throw RunError("FluidSetup has an empty grid");
  // Fields of every cell must fit one message (the coupler refuses such scenes at --check).
  const double cells = static_cast<double>(f.nx()) * f.ny() * f.nz();
  if (static_cast<double>(plumbing::largest_message_bytes(0, static_cast<std::uint64_t>(cells))) >
      static_cast<double>(plumbing::kWireLimitBytes))
    throw RunError("FluidSetup grid of " + std::to_string(f.nx()) + " x " + std::to_string(f.ny()) + " x " +
                   std::to_string(f.nz()) + " cells: its Fields would not fit a message");
  if (!(f.tick_seconds() > 0.0) || !std::isfinite(f.tick_seconds()))
    throw RunError("FluidSetup.tick_seconds must be a finite number > 0, got " + std::to_string(f.tick_seconds()));
  if (f.ticks_per_step() < 1)
    throw RunError("FluidSetup.ticks_per_step must be >= 1, got " + std::to_string(f.ticks_per_step()));
  for (int k = 0; k < 3; ++k) {
    const double lo = plumbing::from_wire(f.box_lo())[k], hi = plumbing::from_wire(f.box_hi())[k];
    if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi))
      throw RunError("FluidSetup.box_hi must exceed box_lo in every component, both finite");
  }
  if (!(f.gas_density() > 0.0) || !std::isfinite(f.gas_density()) || !(f.gas_viscosity() > 0.0) ||
      !std::isfinite(f.gas_viscosity()))
    throw RunError("FluidSetup.gas_density and gas_viscosity must be finite numbers > 0");
  tick_seconds_ = f.tick_seconds();
  // No model of this service takes free-form options (each has its typed message).
  if (!f.options().empty())
    throw InputError("fluid.options." + f.options().begin()->first,
                     "fluid_service's model '" + f.model() + "' takes no such option");

  setup_.grid = Grid{f.nx(), f.ny(), f.nz(), plumbing::from_wire(f.box_lo()), plumbing::from_wire(f.box_hi())};
  setup_.gas = {f.gas_density(), f.gas_viscosity()};
  if (f.inflow_time_size() != f.inflow_velocity_size())
    throw RunError("FluidSetup inflow schedule: times and velocities differ in length");
  for (int i = 0; i < f.inflow_time_size(); ++i)
    setup_.inflow.points.emplace_back(f.inflow_time(i), f.inflow_velocity(i));
  if (f.has_uniform()) setup_.uniform_velocity = plumbing::from_wire(f.uniform().velocity());
  if (f.has_mac()) {
    const wire::MacOptions& m = f.mac();
    setup_.pressure_tolerance = m.pressure_tolerance();
    setup_.max_iterations = m.max_iterations();
    setup_.convection = m.convection();
    setup_.implicit_exchange = !m.explicit_exchange();
    auto wall = [](wire::WallCondition w) { return w == wire::WALL_FREE_SLIP ? fluid::Wall::free_slip : fluid::Wall::no_slip; };
    setup_.wall_x = wall(m.wall_x());
    setup_.wall_z = wall(m.wall_z());
    setup_.preconditioner = m.preconditioner() == wire::PRECONDITIONER_JACOBI ? fluid::Preconditioner::jacobi
                                                                             : fluid::Preconditioner::multigrid;
  }

  model_ = fluid::make_model(f.model(), setup_, "fluid.model");
  const std::size_t n = setup_.grid.cells();
  exchange_.porosity.assign(n, 1.0);
  exchange_.solid_velocity.assign(n, Vec3{});
  exchange_.beta.assign(n, 0.0);
  log::info("model ", f.model(), " on ", f.nx(), " x ", f.ny(), " x ", f.nz(), " cells, ",
            omp_get_max_threads(), " threads");
  fill_fields(answer);
}

void FluidService::accept(const Envelope& data) {
  if (!data.has_exchange())
    throw RunError("fluid_service takes Exchange, got " + plumbing::body_name(data));
  const std::size_t n = setup_.grid.cells();
  const wire::Exchange& x = data.exchange();
  // Each array checked in the pass that copies it: finite, and in its physical range.
  plumbing::read_scalars(x.porosity(), n, "Exchange.porosity", exchange_.porosity, {0.0, 1.0, true});
  plumbing::read_vec3(x.solid_velocity(), n, "Exchange.solid_velocity", exchange_.solid_velocity);
  plumbing::read_scalars(x.beta(), n, "Exchange.beta", exchange_.beta, {0.0, std::numeric_limits<double>::infinity()});
}

void FluidService::advance(Tick from, const wire::Advance& request, plumbing::Reply& answer) {
  if (request.hold()) {  // the coupler holds the gas steady: no step, the same fields
    answer.envelope.mutable_fields()->set_held(true);
    return;
  }
  const Tick until = request.until_tick();
  const double t = static_cast<double>(from) * tick_seconds_;
  const double dt = static_cast<double>(until - from) * tick_seconds_;
  last_ = model_->advance(t, dt, exchange_);
  fill_fields(answer);
}

std::string FluidService::checkpoint() const {
  ByteWriter o;
  o.put(model_->checkpoint());
  o.put(last_);
  return o.take();
}

void FluidService::restore(std::string_view image, plumbing::Reply& answer) {
  ByteReader in(image, "the fluid_service checkpoint");
  std::vector<double> state;
  in.get(state);
  in.get(last_);
  in.finish();
  model_->restore(state);
  fill_fields(answer);
}

void FluidService::fill_fields(plumbing::Reply& answer) const {
  const fluid::Fields& f = model_->fields();  // the model's own arrays, sent from where they are
  wire::Fields* out = answer.envelope.mutable_fields();
  answer.arrays.emplace_back(wire::Fields::kVelocityFieldNumber, f.velocity);
  answer.arrays.emplace_back(wire::Fields::kPressureFieldNumber, f.pressure);
  answer.arrays.emplace_back(wire::Fields::kPressureGradientFieldNumber, f.pressure_gradient);
  out->set_iterations(last_.iterations);
  out->set_residual(last_.residual);
}

}  // namespace cgc::fluid_service
