// coupler: reads a scene, waits for dem_service (and fluid_service) to connect, runs the
// coupling loop and writes run.h5 and summary.json. scripts/run starts all three.
#include <pthread.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <iostream>
#include <optional>
#include <thread>

#include "app/checkpoint.hpp"
#include "app/guards.hpp"
#include "app/orchestrator.hpp"
#include "app/run_dir.hpp"
#include "app/scene.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "plumbing/heap.hpp"

namespace {

constexpr const char* kUsage =
    "usage: coupler SCENE.yaml [--out DIR] [--set key=value ...] [--endpoint ENDPOINT]\n"
    "                          [--keys DIR] [--overwrite | --resume] [--log-level L] [--check [--guards-warn]]\n"
    "       coupler --describe\n"
    "  --out DIR        where run.h5 and summary.json go (default: runs/<scene name>); a directory\n"
    "                   holding a run is refused unless --overwrite or --resume\n"
    "  --overwrite      replace the run in DIR\n"
    "  --resume         continue the run in DIR from its checkpoint.h5 (the same scene; run.duration,\n"
    "                   the timeouts, run.checkpoint_interval and the thread counts may change)\n"
    "  --set key=value  overrides a scene key (validated like the file), e.g. --set run.duration=0.5\n"
    "  --endpoint E     where services connect: ipc://PATH or tcp://HOST:PORT\n"
    "                   (default: ipc://DIR/coupler.sock); tcp://:PORT binds 127.0.0.1\n"
    "  --keys DIR       CURVE: admit only services holding the keys of DIR/dem.pub, DIR/fluid.pub,\n"
    "                   with DIR/coupler.key (scripts/keys DIR makes them); required for tcp\n"
    "                   on a non-loopback address\n"
    "  --check          validate the scene (sizes against this machine's memory included; with --out,\n"
    "                   the run directory), print the services it needs, its name, hash, estimated\n"
    "                   memory and largest message, and the stability criteria with their values and\n"
    "                   limits (docs/STABILITY.md), exit; 2 when one is beyond its hard limit (the run\n"
    "                   checks them again from the DEM's own step when it starts)\n"
    "  --guards-warn    with --check: a criterion beyond its hard limit is printed (\"refused: ...\")\n"
    "                   but --check exits 0, and the run refuses it when it starts (scripts/run and\n"
    "                   the studies, whose refused points are results)\n"
    "  --describe       print the reference of every scene key (Markdown)\n";

struct Options {
  std::string scene, out, endpoint, keys;
  std::vector<std::string> sets;
  bool check = false, describe = false, overwrite = false, resume = false, guards_warn = false;
  cgc::log::Level level = cgc::log::Level::kInfo;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw cgc::InputError(a, "needs a value");
      return argv[++i];
    };
    if (a == "--out") o.out = value();
    else if (a == "--set") o.sets.push_back(value());
    else if (a == "--endpoint") o.endpoint = value();
    else if (a == "--keys") o.keys = value();
    else if (a == "--log-level") o.level = cgc::log::parse_level(value(), "--log-level");
    else if (a == "--check") o.check = true;
    else if (a == "--guards-warn") o.guards_warn = true;
    else if (a == "--overwrite") o.overwrite = true;
    else if (a == "--resume") o.resume = true;
    else if (a == "--describe") o.describe = true;
    else if (a == "--help" || a == "-h") { std::cout << kUsage; std::exit(0); }
    else if (!a.empty() && a[0] == '-') throw cgc::InputError(a, "unknown option\n" + std::string(kUsage));
    else if (o.scene.empty()) o.scene = a;
    else throw cgc::InputError(a, "a second scene file; give one");
  }
  if (o.scene.empty() && !o.describe) throw cgc::InputError("SCENE", std::string("missing\n") + kUsage);
  if (o.overwrite && o.resume) throw cgc::InputError("--resume", "give --overwrite or --resume, not both");
  return o;
}

/// SIGINT and SIGTERM go to one thread, which asks the run to stop after its coupling step
/// with a checkpoint (request_stop); a second one stops at once. No other thread is ever
/// interrupted by them (the mask is set before any thread starts, ZeroMQ's included).
void handle_stop_signals() {
  std::signal(SIGINT, SIG_DFL);  // scripts/run starts the coupler in the background, where
  std::signal(SIGTERM, SIG_DFL);  // SIGINT is ignored: sigwait needs it delivered
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    using Clock = std::chrono::steady_clock;
    Clock::time_point first{};
    for (int count = 0;; ++count) {
      int sig = 0;
      if (sigwait(&set, &sig) != 0) return;
      // Ctrl-C reaches scripts/run and the coupler together, and scripts/run passes it on:
      // what comes within 2 s of the first is the same request.
      if (count > 0 && Clock::now() - first < std::chrono::seconds(2)) {
        --count;
        continue;
      }
      if (count > 0) {
        cgc::log::error(strsignal(sig), " again: stopping at once, without a checkpoint");
        std::_Exit(cgc::kExitInterrupted);
      }
      first = Clock::now();
      cgc::log::warn(strsignal(sig), ": the run stops after this coupling step, with a checkpoint (again: at once)");
      cgc::coupler::request_stop(sig);
    }
  }).detach();
}

}  // namespace

int main(int argc, char** argv) {
  handle_stop_signals();
  cgc::log::init("coupler");
  cgc::plumbing::keep_large_blocks_in_heap();
  try {
    const Options o = parse(argc, argv);
    cgc::log::init("coupler", o.level);
    if (o.describe) {
      std::cout << "# Scene reference\n\nGenerated by `coupler --describe` from the declarations in "
                   "`coupler/app/scene.cpp` (the test `scene_reference_is_current` keeps this file in step).\n"
                   "A path with `[]` is a field of each entry of a list. Ranges: `[a, b]` closed, "
                   "`(a, b]` open at a.\n\n"
                << cgc::plumbing::SceneReader::markdown(cgc::coupler::scene_declarations());
      return cgc::kExitOk;
    }
    cgc::coupler::Scene scene = cgc::coupler::load_scene(o.scene, o.sets);
    const cgc::coupler::RunDirMode mode = o.resume      ? cgc::coupler::RunDirMode::kResume
                                          : o.overwrite ? cgc::coupler::RunDirMode::kOverwrite
                                                        : cgc::coupler::RunDirMode::kNew;
    if (o.check) {
      if (!o.out.empty()) {
        cgc::coupler::RunDirectory dir(o.out, mode, /*check_only=*/true);
        if (o.resume) (void)cgc::coupler::read_checkpoint(o.out, scene);
      }
      std::cout << "services: dem" << (scene.needs_fluid() ? " fluid" : "") << "\n"
                << "dem_engine: " << scene.dem.engine << "\n"
                << "particles: " << scene.particles.size() << "\n"
                << "name: " << scene.name << "\n"
                << "scene_hash: " << scene.hash << "\n"
                << "result_hash: " << scene.result_hash << "\n";
      const cgc::coupler::MemoryEstimate m = cgc::coupler::estimate_memory(
          static_cast<double>(scene.particles.size()), cgc::coupler::cell_total(scene.fluid.cells), scene.needs_fluid());
      std::cout << "memory_estimate_bytes: coupler " << m.coupler << " dem " << m.dem << " fluid " << m.fluid << "\n"
                << "max_message_bytes: " << cgc::coupler::largest_message(scene) << "\n";
      // The stability criteria from the scene alone (the run prints them again from the
      // DEM's answer); a hard limit passed is refused here too (exit 2).
      cgc::coupler::GuardInputs in = cgc::coupler::estimate_inputs(scene);
      // What a run costs at most, in DEM particle-steps: its particles over run.duration at
      // this step (0: the step is left to the DEM, another contact law); scripts/study's ETA.
      std::cout << "run_duration: " << scene.run.duration << "\n"
                << "dem_time_step_estimate: " << in.dt << "\n";
      if (scene.coupling.adaptive) {
        const int level = cgc::coupler::start_level(scene, in);
        in.interval = scene.coupling.interval / static_cast<double>(1 << level);
        std::cout << "coupling_interval: auto, starting at " << in.interval << " s\n";
      }
      const std::vector<cgc::coupler::Criterion> criteria = cgc::coupler::assess(scene, in);
      for (const cgc::coupler::Criterion& c : criteria)
        std::cout << (c.refused() ? "refused: " : c.warns() ? "warning: " : "guard: ") << c.line() << "\n";
      for (const cgc::coupler::Criterion& c : criteria)
        if (c.refused() && !o.guards_warn) throw c.refusal();
      return cgc::kExitOk;
    }
    const std::string out = o.out.empty() ? "runs/" + scene.name : o.out;
    const cgc::coupler::RunDirectory dir(out, mode);
    std::optional<cgc::coupler::Checkpoint> resume;
    if (o.resume) resume = cgc::coupler::read_checkpoint(out, scene);
    std::string endpoint = o.endpoint;
    if (endpoint.empty()) {
      endpoint = "ipc://" + out + "/coupler.sock";
      if (endpoint.size() > 100) endpoint = "ipc:///tmp/cgcosim-" + std::to_string(getpid()) + ".sock";
    }
    cgc::coupler::Orchestrator run(std::move(scene), out, endpoint, o.keys, std::move(resume));
    return run.run();
  } catch (const cgc::InputError& e) {
    cgc::log::error(e.what());
    return cgc::kExitBadInput;
  } catch (const std::exception& e) {
    cgc::log::error(e.what());
    return cgc::kExitRunFailed;
  }
}
