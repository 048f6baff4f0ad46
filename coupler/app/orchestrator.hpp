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
#include <string>

#include "app/recorder.hpp"
#include "app/scene.hpp"
#include "app/state.hpp"
#include "core/ticks.hpp"

namespace cgc::coupler {

class Links;
class Interphase;
class CouplingScheme;

class Orchestrator {
 public:
  /// `out_dir` receives run.h5 and summary.json; `endpoint` is where services connect;
  /// `keys_dir`, when not empty, holds the CURVE keys the services must present.
  Orchestrator(Scene scene, std::string out_dir, std::string endpoint, std::string keys_dir = "");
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

  Scene scene_;
  std::string endpoint_, keys_dir_;
  Recorder recorder_;
  CouplerState state_;
  TimeBase time_;
  Tick end_tick_ = 0, ticks_per_frame_ = 0;
  std::unique_ptr<Links> links_;
  std::unique_ptr<Interphase> interphase_;
  std::unique_ptr<CouplingScheme> scheme_;
};

}  // namespace cgc::coupler
