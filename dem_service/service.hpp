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
  void setup(const cgcosim::wire::Setup& setup, plumbing::Envelope& answer) override;
  void accept(const plumbing::Envelope& data) override;
  void advance(Tick from, Tick until, plumbing::Envelope& answer) override;

 private:
  void fill_state(plumbing::Envelope& answer, bool with_radii) const;
  std::unique_ptr<dem::Solver> solver_;
};

}  // namespace cgc::dem_service
