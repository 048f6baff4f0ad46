#pragma once
// The run's output (README "Output"): run.h5 (attributes, one series row per coupling
// step, frames) with its XDMF index run.xdmf, bed.h5 at the end, summary.json, and the
// progress lines. It measures what the series hold (coupling/measure.hpp) and keeps the
// bed series in CouplerState.
#include <chrono>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "app/scene.hpp"
#include "app/services.hpp"
#include "app/state.hpp"
#include "core/grid.hpp"
#include "core/ticks.hpp"
#include "plumbing/h5.hpp"
#include "plumbing/xdmf.hpp"

namespace cgc::coupler {

/// How the run ended and what it cost, for summary.json.
struct RunReport {
  std::string status = "ok";  ///< ok | failed | bad_input | interrupted
  std::string error;          ///< why it failed
  LinkCosts dem, fluid;       ///< the services' compute and the coupler's waits
  LinkTraffic traffic;
  std::string porosity_scheme;  ///< in use (fluid runs)
  std::size_t floor_hits = 0;   ///< cells where the porosity floor acted
  double resumed_from = -1.0;   ///< simulated time of the checkpoint this run resumed [s]; < 0: none
  double checkpoint_time = -1.0;  ///< of the last checkpoint written [s]; < 0: none
  std::size_t checkpoints = 0;    ///< written by this run
};

class Recorder {
 public:
  /// Writes into `out_dir`; nothing is created before start().
  Recorder(const Scene& scene, std::string out_dir);
  ~Recorder();

  /// Creates run.h5 with the scene's text and hash, writes summary.json with the status
  /// "running", and starts the clock.
  void start();
  /// As start(), for a resumed run: takes up run.h5 where `at` says (cutting off what the
  /// stopped run wrote after its checkpoint) with the frames `frames`; `from` is the step of
  /// the checkpoint, where this process's rates and ETA count from; `wall_before` [s] is
  /// the run's wall time until the checkpoint (Checkpoint::wall_seconds; < 0: not known).
  void resume(const plumbing::RunFile::Continue& at, const std::vector<plumbing::XdmfFrame>& frames, Tick from,
              double wall_before);
  /// The run's wall time so far over all its processes [s]; < 0 when an earlier part of
  /// it is not known.
  double run_wall() const;
  /// A resumed run's state as restored from the checkpoint: summary.json's wall_share and
  /// per_step_ms are of this process (its costs and coupling steps since then).
  void restored(const CouplerState& state) {
    costs_before_ = state.costs;
    steps_before_ = state.coupling_steps;
  }
  /// Throws RunError unless the disk has room for a checkpoint of `bytes`.
  void check_room_for_checkpoint(double bytes) const { check_space(out_dir_ + "/checkpoint.h5", 2.0 * bytes + 65536.0); }
  /// Flushes run.h5 and says where it stands (for a checkpoint).
  plumbing::RunFile::Continue flush_for_checkpoint();
  const std::vector<plumbing::XdmfFrame>& frames() const { return frames_; }
  /// Records the time base once the DEM has chosen it (run.h5 attributes, progress).
  void set_time(const TimeBase& time, Tick end_tick);
  /// Appends one row of every series for the state at state.tick; `fluid_force` [N] is the
  /// fluid force on each particle over the last step (empty: none).
  void record(CouplerState& state, std::span<const Vec3> fluid_force);
  /// Writes a frame of the particles and, in a fluid run, the fields; flushes run.h5 and
  /// rewrites run.xdmf to name it.
  void write_frame(CouplerState& state);
  /// Writes bed.h5: the particles now, in the layout `particles.file` reads.
  void write_bed(const CouplerState& state) const;
  /// Prints a progress line (at most every 2 s unless `final`).
  void progress(const CouplerState& state, bool final);
  /// Flushes run.h5 (if started) and writes summary.json.
  void finish(const CouplerState& state, const RunReport& report);

  const std::string& out_dir() const { return out_dir_; }

  /// The rms particle speed of `state` [m/s], mass-weighted, of the particles in the box
  /// (translation only: core/motion.hpp says why).
  static double rms_speed(const CouplerState& state);

 private:
  using Clock = std::chrono::steady_clock;
  const Scene& scene_;
  std::string out_dir_;
  Grid grid_;
  TimeBase time_;
  Tick end_tick_ = 0;
  Tick first_tick_ = 0;  ///< the step this process started from (a resumed run's checkpoint)
  double wall_before_ = 0.0;  ///< the run's wall time before this process [s]; < 0: not known
  CouplerCosts costs_before_;  ///< the costs of the processes before this one (restored())
  std::size_t steps_before_ = 0;  ///< their coupling steps
  std::unique_ptr<plumbing::RunFile> run_;
  std::vector<plumbing::XdmfFrame> frames_;  ///< those in run.h5, for run.xdmf
  void write_index() const;  ///< run.xdmf for frames_
  /// Throws RunError naming `file` unless the run directory's disk has `bytes` free.
  void check_space(const std::string& file, double bytes) const;
  std::size_t rows_at_last_frame_ = 0;  ///< series rows when the last frame was written
  void write_running() const;  ///< summary.json saying that the run is under way
  Clock::time_point start_, last_progress_;
};

}  // namespace cgc::coupler
