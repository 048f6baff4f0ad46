#pragma once
// The coupler's run: the handshake, the setup of both services, the coupling loop in
// integer ticks, and a clean stop when anything fails (docs/PROTOCOL.md gives the message
// order). It holds the parts and the run's state and does nothing they can do themselves:
//   links (links.hpp)           the services over the protocol
//   interphase (interphase.hpp) particles to cells and back, on the coupler's side
//   scheme (scheme.hpp)         the order of one coupling step
//   recorder (recorder.hpp)     run.h5, bed.h5, summary.json, progress
//   CouplerState (state.hpp)    everything a later step depends on
#include <memory>
#include <optional>
#include <string>

#include "app/checkpoint.hpp"
#include "app/recorder.hpp"
#include "app/scene.hpp"
#include "app/state.hpp"
#include "core/ticks.hpp"

namespace cgc::coupler {

class Links;
class Interphase;
class CouplingScheme;
class RunWatch;

/// Asks the run to stop (from a signal's thread): after the coupling step under way it
/// writes a checkpoint (when the services offer them), summary.json with the status
/// "interrupted", and run() returns kExitInterrupted. `signal` names it in the log.
void request_stop(int signal);

class Orchestrator {
 public:
  /// `out_dir` receives run.h5 and summary.json; `endpoint` is where services connect;
  /// `keys_dir`, when not empty, holds the CURVE keys the services must present;
  /// `resume`: the checkpoint (read_checkpoint) this run continues.
  Orchestrator(Scene scene, std::string out_dir, std::string endpoint, std::string keys_dir = "",
               std::optional<Checkpoint> resume = std::nullopt);
  ~Orchestrator();

  /// Runs the scene to its end. Returns the exit code: 0 done, 1 failed, 2 bad input
  /// (found here or refused by a service, e.g. a step above the DEM's stable bound).
  int run();

 private:
  /// Sends both Setups, takes the answers at tick 0 and builds the coupling for them.
  void set_up();
  /// True when the run has its answer before run.duration: the bed has settled
  /// (run.settle_speed) or every run.stop_when series is known; says why in state_.stop.
  bool answer_known();
  /// Takes the pressure-solve statistics of the fields just received.
  void account_gas();
  /// After set_up(): the coupler's state and the services' from the checkpoint resume_.
  void restore();
  /// The coupling interval of the next step [s].
  double interval() const;
  /// Writes checkpoint.h5 at state_.tick (counted in `report`).
  void write_checkpoint(RunReport& report);

  Scene scene_;
  std::string endpoint_, keys_dir_;
  Recorder recorder_;
  CouplerState state_;
  TimeBase time_;
  Tick end_tick_ = 0, ticks_per_frame_ = 0;
  std::unique_ptr<Links> links_;
  std::unique_ptr<Interphase> interphase_;
  std::unique_ptr<CouplingScheme> scheme_;
  std::unique_ptr<RunWatch> watch_;
  std::optional<Checkpoint> resume_;
};

}  // namespace cgc::coupler
