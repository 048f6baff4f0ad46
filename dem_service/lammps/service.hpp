#pragma once
// dem_lammps' service adapter: the DEM half of the protocol (docs/PROTOCOL.md) in front of
// the LAMMPS engine (engine.hpp), on the leader rank. It reads the wire as dem_service does
// (wire_setup.hpp), chooses the step as dem_service does (dem::choose_time_step), and answers
// every Advance with the whole State, gathered in id order.
//
// Hello offers contact:linear_spring_dashpot and engine:lammps; not checkpoint, sleep or
// linearised_drag, so the coupler refuses the scenes that need them (exit 2, naming the key).
#include "engine.hpp"
#include "plumbing/service_loop.hpp"
#include "wire_setup.hpp"

namespace cgc::dem_lammps {

class LammpsService final : public plumbing::ServiceHandler {
 public:
  explicit LammpsService(Engine& engine) : engine_(engine) {}
  cgcosim::wire::Role role() const override { return cgcosim::wire::ROLE_DEM; }
  std::string program() const override;
  std::vector<std::string> capabilities() const override;
  void setup(const cgcosim::wire::Setup& setup, plumbing::Reply& answer) override;
  void accept(const plumbing::Envelope& data) override;
  void advance(Tick from, const cgcosim::wire::Advance& request, plumbing::Reply& answer) override;

 private:
  void fill_state(plumbing::Reply& answer, bool with_radii, bool with_angular_velocity) const;
  Engine& engine_;
  dem_service::HeldForces held_;
};

}  // namespace cgc::dem_lammps
