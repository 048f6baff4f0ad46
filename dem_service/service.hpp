#pragma once
// The DEM service adapter: protocol messages in, dem_core calls, protocol messages out.
// The one mapping between the wire's DemSetup and dem_core's Params.
#include <memory>

#include "dem/solver.hpp"
#include "plumbing/service_loop.hpp"
#include "wire_setup.hpp"

namespace cgc::dem_service {

class DemService final : public plumbing::ServiceHandler {
 public:
  cgcosim::wire::Role role() const override { return cgcosim::wire::ROLE_DEM; }
  std::string program() const override;
  /// The contact laws of dem_core, as "contact:NAME", and "engine:native", "sleep",
  /// "linearised_drag", "open_faces".
  std::vector<std::string> capabilities() const override;
  void setup(const cgcosim::wire::Setup& setup, plumbing::Reply& answer) override;
  void accept(const plumbing::Envelope& data) override;
  void advance(Tick from, const cgcosim::wire::Advance& request, plumbing::Reply& answer) override;
  std::string checkpoint_format() const override { return "dem_service 3"; }
  /// The solver's image (dem::Solver::save) and what this adapter keeps between messages:
  /// the particles as the coupler knows them (for partial answers) and the last forces.
  std::string checkpoint() const override;
  void restore(std::string_view image, plumbing::Reply& answer) override;

 private:
  /// The State answer; `may_be_partial`: it may carry the changed particles only (State.partial).
  void fill_state(plumbing::Reply& answer, bool with_radii, bool with_angular_velocity, bool may_be_partial);
  std::unique_ptr<dem::Solver> solver_;
  std::uint64_t sent_revision_ = 0;  ///< solver revision at the last State
  /// By particle id: the particles as the coupler knows them (the last State and those
  /// before), kept only where partial answers are told against them (keeps_particles).
  std::vector<Vec3> position_, velocity_;
  /// Whether partial answers can happen: with sleeping on only, and they are told against
  /// the particles as last sent. Without sleeping, every State after a step is whole, and
  /// streamed from the solver without a copy.
  bool keeps_particles() const;
  /// Adds the solver's by-id array `what` to `answer` as field `field`, written into the
  /// frame from the solver's memory as it is sent.
  void add_streamed(plumbing::Reply& answer, int field, dem::Solver::ById what) const;
  /// The partial answer: ids that changed since the last State, and their new values.
  std::vector<std::uint32_t> changed_;
  std::vector<Vec3> changed_position_, changed_velocity_;
  /// Fills changed_* (and brings position_/velocity_ up to date) unless more than a quarter
  /// changed (false: send all); `none`: the solver says nothing changed.
  bool take_changes(bool none);
  /// The bulk figures of State, and the particles removed since the last one.
  void fill_bulk(cgcosim::wire::State& state);
  std::size_t sent_removed_ = 0;  ///< entries of solver_->removed() already reported
  std::vector<double> radius_;
  /// The last forces by particle id (a partial Forces updates some of them).
  HeldForces held_;
};

}  // namespace cgc::dem_service
