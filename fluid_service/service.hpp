#pragma once
// The fluid service adapter: protocol messages in, fluid_core calls, protocol messages out.
#include <memory>

#include "fluid/model.hpp"
#include "plumbing/service_loop.hpp"

namespace cgc::fluid_service {

class FluidService final : public plumbing::ServiceHandler {
 public:
  cgcosim::wire::Role role() const override { return cgcosim::wire::ROLE_FLUID; }
  std::string program() const override;
  std::vector<std::string> capabilities() const override;
  void setup(const cgcosim::wire::Setup& setup, plumbing::Reply& answer) override;
  void accept(const plumbing::Envelope& data) override;
  void advance(Tick from, const cgcosim::wire::Advance& request, plumbing::Reply& answer) override;
  std::string checkpoint_format() const override { return "fluid_service 1"; }
  /// The model's state (fluid::Model::checkpoint) and the report of its last step.
  std::string checkpoint() const override;
  void restore(std::string_view image, plumbing::Reply& answer) override;

 private:
  void fill_fields(plumbing::Reply& answer) const;
  std::unique_ptr<fluid::Model> model_;
  fluid::Setup setup_;
  fluid::Exchange exchange_;
  fluid::StepReport last_;
  double tick_seconds_ = 0.0;
};

}  // namespace cgc::fluid_service
