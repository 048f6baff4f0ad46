#pragma once
// The DEM service adapter: protocol messages in, dem_core calls, protocol messages out.
#include <memory>

#include "dem/solver.hpp"
#include "plumbing/service_loop.hpp"

namespace cgc::dem_service {

class DemService final : public plumbing::ServiceHandler {
 public:
  cgcosim::wire::Role role() const override { return cgcosim::wire::ROLE_DEM; }
  std::string program() const override;
  void setup(const cgcosim::wire::Setup& setup, plumbing::Reply& answer) override;
  void accept(const plumbing::Envelope& data) override;
  void advance(Tick from, Tick until, plumbing::Reply& answer) override;

 private:
  void fill_state(plumbing::Reply& answer, bool with_radii);
  std::unique_ptr<dem::Solver> solver_;
  std::vector<Vec3> position_, velocity_;  ///< by particle id, for the last answer
  std::vector<double> radius_;
};

}  // namespace cgc::dem_service
