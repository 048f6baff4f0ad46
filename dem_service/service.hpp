#pragma once
// The DEM service adapter: protocol messages in, dem_core calls, protocol messages out.
// The one mapping between the wire's DemSetup and dem_core's Params.
#include <memory>

#include "dem/solver.hpp"
#include "plumbing/service_loop.hpp"

namespace cgc::dem_service {

class DemService final : public plumbing::ServiceHandler {
 public:
  cgcosim::wire::Role role() const override { return cgcosim::wire::ROLE_DEM; }
  std::string program() const override;
  /// The contact laws of dem_core, as "contact:NAME".
  std::vector<std::string> capabilities() const override;
  void setup(const cgcosim::wire::Setup& setup, plumbing::Reply& answer) override;
  void accept(const plumbing::Envelope& data) override;
  void advance(Tick from, const cgcosim::wire::Advance& request, plumbing::Reply& answer) override;

 private:
  void fill_state(plumbing::Reply& answer, bool with_radii, bool with_angular_velocity);
  std::unique_ptr<dem::Solver> solver_;
  std::vector<Vec3> position_, velocity_, angular_velocity_;  ///< by particle id, for the last answer
  std::vector<double> radius_;
};

}  // namespace cgc::dem_service
