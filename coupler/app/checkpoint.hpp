#pragma once
// Checkpoints of a run (scene run.checkpoint_interval, SIGINT and SIGTERM, the end of a run
// that writes them): `checkpoint.h5` in the run directory holds the coupler's state
// (CouplerState, the interphase's last mapping and forces, where run.h5 stands) and each
// service's own image (its answer to Checkpoint), with the scene, its resume hash and the
// layout of every image. `coupler --resume` continues from it bit for bit: the services get
// the same Setup and then their image (Restore), the coupler its state, run.h5 is cut back
// to the checkpoint and goes on.
#include <string>
#include <string_view>
#include <vector>

#include "app/scene.hpp"
#include "app/state.hpp"
#include "plumbing/h5.hpp"
#include "plumbing/xdmf.hpp"

namespace cgc::coupler {

/// The layout of the coupler's image; a checkpoint of another is refused.
inline constexpr const char* kCheckpointLayout = "cgcosim checkpoint 3 (protocol 3)";

struct Checkpoint {
  Tick tick = 0;
  double time_step = 0.0;       ///< the DEM step of the run [s]
  Tick ticks_per_coupling = 1;  ///< DEM steps per coupling interval
  std::string scene_text, scene_hash, resume_hash;
  std::string state;       ///< CouplerState (save_state)
  std::string interphase;  ///< Interphase::save (empty without gas)
  plumbing::RunFile::Continue output;       ///< where run.h5 stands
  std::vector<plumbing::XdmfFrame> frames;  ///< the frames in run.h5, for run.xdmf
  ServiceImage dem, fluid;                  ///< fluid: empty without gas
  /// The run's wall time when it was written, over every process of it until then [s];
  /// < 0: not known (a checkpoint of an older coupler, or of a run resumed from one).
  double wall_seconds = -1.0;
  /// The quiet steps taken before it (CouplerState::quiet_steps; 0 in an older checkpoint).
  std::size_t quiet_steps = 0;
};

/// `out_dir`/checkpoint.h5.
std::string checkpoint_path(const std::string& out_dir);

/// Writes `c` atomically to checkpoint_path(out_dir); `state` adds readable particle arrays.
void write_checkpoint(const std::string& out_dir, const Checkpoint& c, const CouplerState& state);

/// Reads checkpoint_path(out_dir) for `scene`. Throws InputError on "--resume" (exit 2) when
/// there is none, it is damaged, of another layout, or of a scene that differs in a key
/// other than resume_free_keys() (naming the first such key).
Checkpoint read_checkpoint(const std::string& out_dir, const Scene& scene);

/// The image of everything in `state`, and back.
std::string save_state(const CouplerState& state);
void load_state(std::string_view image, CouplerState& state);

}  // namespace cgc::coupler
