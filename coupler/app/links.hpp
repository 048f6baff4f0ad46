#pragma once
// The coupler's links to its two services over the protocol (docs/PROTOCOL.md): the
// handshake and its capability checks, the translation of the scene into each service's
// Setup, the per-step messages both ways, the deadlines and the queue of answers that
// arrive before they are awaited, and stopping the services. This part (links.cpp and
// link_messages.hpp) is the only coupler code that sees the generated Protobuf types; the
// rest sees the DemPeer and FluidPeer interfaces of services.hpp.
#include <memory>
#include <string>

#include "app/scene.hpp"
#include "app/services.hpp"
#include "core/error.hpp"
#include "core/ticks.hpp"

namespace cgc::coupler {

/// A service that failed, vanished, hung or broke the protocol. Exit code 1.
class ServiceFailure : public RunError {
 public:
  using RunError::RunError;
};

class Links;

/// The DEM service.
class DemLink final : public DemPeer {
 public:
  /// Sends the scene's DEM part (particles, contact law, walls, the step it asks for).
  void send_setup(const Scene& scene);
  /// Waits for the answer to Setup: the state at tick 0 (radii included) into `into`, and
  /// the step the DEM chose, checked against the scene's coupling interval.
  DemStep await_setup(const Scene& scene, DemState& into);

  void send_forces(Tick tick, const ForcesOut& forces) override;
  void advance(Tick from, Tick until, bool with_angular_velocity) override;
  void await_state(Tick tick, DemState& into) override;

  /// Checkpoints: asks for the DEM's image at `tick` (after its answer stamped `tick`) ...
  void request_checkpoint(Tick tick);
  /// ... and waits for it.
  ServiceImage await_checkpoint(Tick tick);
  /// After await_setup(): continues the DEM from `image` at `tick`; its answer (the whole
  /// state at `tick`) goes into `into`.
  void restore(Tick tick, const ServiceImage& image, DemState& into);

  const LinkCosts& costs() const;

 private:
  friend class Links;
  explicit DemLink(Links& links) : links_(links) {}
  Links& links_;
};

/// The fluid service.
class FluidLink final : public FluidPeer {
 public:
  /// Sends the scene's fluid part on the time base `time` the DEM chose.
  void send_setup(const Scene& scene, const TimeBase& time);

  void send_exchange(Tick tick, const ExchangeOut& exchange) override;
  void advance(Tick from, Tick until) override;
  void hold(Tick from, Tick until) override;
  void await_fields(Tick tick, GasState& into) override;

  /// Checkpoints, as DemLink's.
  void request_checkpoint(Tick tick);
  ServiceImage await_checkpoint(Tick tick);
  void restore(Tick tick, const ServiceImage& image, GasState& into);

  const LinkCosts& costs() const;

 private:
  friend class Links;
  explicit FluidLink(Links& links) : links_(links) {}
  Links& links_;
};

/// The coupler's socket and its two links.
class Links {
 public:
  /// Binds `endpoint`, with CURVE when `keys_dir` is not empty (plumbing::read_keys);
  /// `step_timeout` [s] is the longest wait for one answer (see Impl::deadline); ZeroMQ
  /// refuses a message over `max_message_bytes` (largest_message_bytes(scene)). Messages
  /// from processes that are no service of this run are logged and dropped.
  Links(const std::string& endpoint, double step_timeout, std::int64_t max_message_bytes,
        const std::string& keys_dir = "");
  ~Links();
  Links(const Links&) = delete;
  Links& operator=(const Links&) = delete;

  /// The bound endpoint.
  const std::string& endpoint() const;

  /// Waits up to `connect_timeout` [s] for the Hello of the DEM and, when `scene` needs
  /// one, the fluid; refuses a wrong role or a second Hello (an unneeded service is told
  /// and ignored, like any process of another name); checks
  /// that the DEM offers the scene's contact law and the fluid its model (InputError
  /// naming the key, listing what is offered).
  void handshake(const Scene& scene, double connect_timeout);

  DemLink& dem() { return dem_; }
  FluidLink& fluid() { return fluid_; }

  /// Whether every service of the run offered checkpoints in its Hello.
  bool checkpoints() const;

  /// Sends Shutdown stamped `tick` to every connected service.
  void stop(Tick tick, const std::string& reason);

  LinkTraffic traffic() const;

 private:
  friend class DemLink;
  friend class FluidLink;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  DemLink dem_{*this};
  FluidLink fluid_{*this};
};

}  // namespace cgc::coupler
