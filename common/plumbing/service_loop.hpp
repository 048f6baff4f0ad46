#pragma once
// The lifecycle every service shares (docs/PROTOCOL.md): connect, Hello, Setup, then
// answer data and Advance messages until Shutdown. A service supplies a handler with
// three calls; its main() is then a few lines. Errors in the handler are reported to the
// coupler as an Error message and end the service with exit code 1.
#include <string>
#include <string_view>
#include <vector>

#include "core/ticks.hpp"
#include "plumbing/transport.hpp"

namespace cgc::plumbing {

/// A service's answer: the envelope and the large arrays sent with it, which stay the
/// handler's (see ArrayField: they must live until the next call to the handler).
struct Reply {
  Envelope envelope;
  std::vector<ArrayField> arrays;
};

class ServiceHandler {
 public:
  virtual ~ServiceHandler() = default;
  /// "dem" or "fluid": the routing id, and the role in Hello.
  virtual cgcosim::wire::Role role() const = 0;
  /// Program name and version for Hello.
  virtual std::string program() const = 0;
  /// What the service offers, announced in Hello (e.g. "model:uniform").
  virtual std::vector<std::string> capabilities() const { return {}; }
  /// Builds the solver from Setup and fills the first answer (State or Fields at tick 0).
  virtual void setup(const cgcosim::wire::Setup& setup, Reply& answer) = 0;
  /// Takes a data message held over the next Advance (Forces for DEM, Exchange for
  /// fluid). Throws RunError on a message it does not accept.
  virtual void accept(const Envelope& data) = 0;
  /// Advances from tick `from` to `request.until_tick()` and fills the answer.
  virtual void advance(Tick from, const cgcosim::wire::Advance& request, Reply& answer) = 0;

  /// Checkpoints (announced as the capability "checkpoint" when this returns a name): the
  /// name of the layout of checkpoint()'s image, e.g. "dem_service 1"; empty: none.
  virtual std::string checkpoint_format() const { return {}; }
  /// Everything the next advance depends on, between two advances (after setup()).
  virtual std::string checkpoint() const { return {}; }
  /// After setup() with the Setup of the run that wrote `image`: continues from it and fills
  /// the answer (a full State or Fields). Throws RunError on an image that does not fit.
  virtual void restore(std::string_view image, Reply& answer);
};

/// Parses the service command line (`--connect ENDPOINT [--log-level L]
/// [--timeout SECONDS]`), runs the lifecycle, and returns the exit code.
int run_service(int argc, char** argv, ServiceHandler& handler);

}  // namespace cgc::plumbing
