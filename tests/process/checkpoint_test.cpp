// Checkpoints and the run directory, through the real processes: a run killed or
// interrupted and resumed from its checkpoint is bit-identical to one that ran through, on
// another thread count; a checkpoint of another scene is refused; a run directory is never
// written by two runs, never mixed with an old run's files, and a full disk stops a run
// cleanly with its output readable.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "plumbing/h5.hpp"
#include "process.hpp"

namespace cgc::test {
namespace {

pid_t read_pid(const std::string& path) { return static_cast<pid_t>(std::atol(read_file(path).c_str())); }

/// Waits up to `seconds` for process `pid` to end.
bool gone(pid_t pid, double seconds) {
  for (int i = 0; i < seconds * 20 && alive(pid); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return !alive(pid);
}

std::string compare(const std::string& a, const std::string& b) {
  const Finished f = run_command(script("compare_runs") + " --other-threads " + a + " " + b, 120);
  return f.status == 0 ? "" : "compare_runs exit " + std::to_string(f.status) + ":\n" + f.output;
}

// The tiny poured bed of tests/process/tiny_bed.yaml with gas, 0.6 s: it settles, and in the
// second variant falls asleep, so that the DEM answers with the particles that moved only and
// the gas is held steady (the coupler's partial re-mapping and kept forces cross the
// checkpoint too); its loose thresholds (20 and 15 times the defaults) make it sleep early,
// each grain as it is ready (run.skip.sleep_batch 0: in batches of a fifth, stopped at once
// at up to 2 cm/s, the 80 grains jolt each other awake for most of the run). Checkpoints
// every 0.05 s.
// The third variant has a gas grid of 110,592 cells, whose image (4.5 MB) travels in two
// parts, 0.012 s with checkpoints every 0.002 s.
struct Case {
  const char* name;
  const char* sets;
  const char* kill_after;  ///< the checkpoint after which the run is killed
};
const Case kCases[] = {
    {"poured", " --set run.duration=0.6 --set run.checkpoint_interval=0.05 --set output.frame_interval=0.05",
     "checkpoint at t = 0.3"},
    {"asleep",  // 2.4 s: with quiet steps the sleeping bed runs so fast that a shorter run
                // could end before the kill or the interrupt lands
     " --set run.duration=2.4 --set run.checkpoint_interval=0.05 --set output.frame_interval=0.05"
     " --set run.skip.sleep=true --set run.skip.steady_gas=true --set run.skip.sleep_speed=0.02"
     " --set run.skip.sleep_force=0.3 --set run.skip.gas_tolerance=1e-2 --set gas.inflow_velocity=0.2"
     " --set run.skip.sleep_batch=0",
     "checkpoint at t = 0.3"},
    {"fine_gas",
     " --set run.duration=0.012 --set run.checkpoint_interval=0.002 --set output.frame_interval=0.004"
     " --set fluid.cells=[32,108,32] --set coupling.interval=5e-4",
     "checkpoint at t = 0.006"},
    // An automatic coupling interval (guards.hpp IntervalControl) that halves early at 3 m/s:
    // its level crosses the checkpoint with the rest of the coupler's state.
    {"auto_interval",
     " --set run.duration=0.2 --set run.checkpoint_interval=0.04 --set output.frame_interval=0.04"
     " --set coupling.interval=auto --set coupling.max_interval=4e-3 --set gas.inflow_velocity=3.0",
     "checkpoint at t = 0.12"},
    // An open top (dem.walls.y_max: false) at 8 m/s: grains leave from t = 0.12 s on, before
    // and after the checkpoint, and the removed set crosses it (DEM, service and coupler).
    {"open_top",
     " --set run.duration=0.3 --set run.checkpoint_interval=0.05 --set output.frame_interval=0.05"
     " --set dem.walls.y_max=false --set gas.inflow_velocity=8 --set coupling.interval=2e-4",
     "checkpoint at t = 0.15"},
};

std::string bed_args(const Case& c) { return std::string(CGC_SOURCE_DIR) + "/tests/process/tiny_bed.yaml" + c.sets; }

class Resume : public testing::TestWithParam<Case> {};

TEST_P(Resume, AKilledRunResumedIsBitIdenticalToOneThatRanThrough) {
  const Case& c = GetParam();
  const std::string whole = fresh_dir(std::string("whole_") + c.name);
  const std::string cut = fresh_dir(std::string("cut_") + c.name);
  const Finished w = run_command(run_script() + " " + bed_args(c) + " --out " + whole + " --threads 1", 300);
  ASSERT_EQ(w.status, 0) << w.output;

  // The run that is killed: once the checkpoint `kill_after` is written, the DEM is stopped (so
  // the coupler waits, not writes) and the coupler killed, as a crash would.
  BackgroundRun run(bed_args(c) + " --out " + cut + " --threads 1", cut + "/run.out");
  ASSERT_TRUE(wait_for_text(cut + "/coupler.log", c.kill_after, 120)) << read_file(cut + "/run.out");
  const pid_t dem = read_pid(cut + "/dem.pid"), coupler = read_pid(cut + "/coupler.pid");
  ASSERT_EQ(kill(dem, SIGSTOP), 0);
  ASSERT_EQ(kill(coupler, SIGKILL), 0);
  kill(dem, SIGCONT);
  EXPECT_EQ(run.wait(30), 128 + SIGKILL) << read_file(cut + "/run.out");
  EXPECT_NE(read_file(cut + "/summary.json").find("\"status\": \"running\""), std::string::npos)
      << "a killed run's summary says it did not finish";

  // Resumed on two threads per service: the results may not depend on it.
  const Finished r = run_command(run_script() + " " + bed_args(c) + " --resume " + cut + " --threads 2", 300);
  ASSERT_EQ(r.status, 0) << r.output;
  // From `kill_after` or a later checkpoint: a sleeping bed runs 0.05 s in a few ms, so it
  // may write more before the kill lands (seen once on a loaded machine: from 0.45 s).
  const std::size_t from = r.output.find("resumed from the checkpoint at t = ");
  ASSERT_NE(from, std::string::npos) << r.output;
  const double resumed_at = std::atof(r.output.c_str() + from + 35);
  const std::string kill = c.kill_after;
  EXPECT_GE(resumed_at, std::atof(kill.c_str() + kill.find("t = ") + 4) - 1e-12) << r.output;
  EXPECT_EQ(compare(whole, cut), "");
  if (std::string(c.name) == "fine_gas") {  // the image in parts
    EXPECT_NE(read_file(cut + "/fluid.log").find("in 2 parts"), std::string::npos) << read_file(cut + "/fluid.log");
  }
  if (std::string(c.name) == "auto_interval") {  // the interval changed before the checkpoint
    const std::string s = read_file(cut + "/summary.json");
    EXPECT_GT(json_number(s, "halvings", "automatic_interval"), 0.0) << s;
  }
  if (std::string(c.name) == "open_top") {  // particles left before and after the checkpoint
    const auto removed = plumbing::read_dataset(cut + "/run.h5", "/series/particles_removed", "run.h5").values;
    const auto time = plumbing::read_dataset(cut + "/run.h5", "/series/time", "run.h5").values;
    ASSERT_EQ(removed.size(), time.size());
    double at_checkpoint = 0.0;
    for (std::size_t k = 0; k < time.size(); ++k)
      if (time[k] <= resumed_at + 1e-12) at_checkpoint = removed[k];
    EXPECT_GT(at_checkpoint, 0.0);
    EXPECT_GT(removed.back(), at_checkpoint);
  }
  if (std::string(c.name) == "poured") {
    // The resumed process's rate counts its own steps, from the checkpoint, over its own
    // wall time (it counted every step from t = 0 before); wall_seconds is the whole run's,
    // the killed process's until its checkpoint (wall_seconds_before) and this one's.
    const std::string s = read_file(cut + "/summary.json");
    const double own = json_number(s, "dem_steps") -
                       std::round(json_number(s, "resumed_from_time") / json_number(s, "dem_time_step"));
    ASSERT_GT(own, 0.0) << s;
    EXPECT_LT(own, json_number(s, "dem_steps")) << s;
    const double before = json_number(s, "wall_seconds_before");
    EXPECT_GT(before, 0.0) << s;
    EXPECT_NEAR(json_number(s, "particle_steps_per_second") * (json_number(s, "wall_seconds") - before) /
                    (own * json_number(s, "particles")), 1.0, 1e-9) << s;
  }
  if (std::string(c.name) == "asleep") {  // the skips were exercised across the checkpoint
    const std::string s = read_file(cut + "/summary.json");
    EXPECT_GT(json_number(s, "fluid_steps_held"), 0.0) << s;
    EXPECT_GT(json_number(s, "partial", "mappings"), 0.0) << s;
  }
}

class Interrupt : public testing::TestWithParam<Case> {};

TEST_P(Interrupt, AnInterruptedRunStopsWithACheckpointAndGoesOnFromIt) {
  const Case& c = GetParam();
  const std::string whole = fresh_dir(std::string("whole2_") + c.name);
  const std::string cut = fresh_dir(std::string("int_") + c.name);
  const std::string args = bed_args(c) + " --set run.checkpoint_interval=0";  // only on the signal
  ASSERT_EQ(run_command(run_script() + " " + args + " --out " + whole, 300).status, 0);
  BackgroundRun run(args + " --out " + cut, cut + "/run.out");
  ASSERT_TRUE(wait_for_text(cut + "/coupler.log", "coupling steps", 120)) << read_file(cut + "/run.out");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // into the run (1-2 s in all)
  ASSERT_EQ(kill(read_pid(cut + "/coupler.pid"), SIGINT), 0);
  EXPECT_EQ(run.wait(60), 130) << read_file(cut + "/run.out");
  const std::string summary = read_file(cut + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"interrupted\""), std::string::npos) << summary;
  const double stopped = json_number(summary, "sim_seconds");
  EXPECT_GT(stopped, 0.0);
  const std::string sets = c.sets, key = "run.duration=";  // before the run's end
  EXPECT_LT(stopped, std::atof(sets.c_str() + sets.find(key) + key.size()));
  EXPECT_EQ(json_number(summary, "time", "checkpoint"), stopped) << summary;
  const Finished r = run_command(run_script() + " " + args + " --resume " + cut, 300);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(compare(whole, cut), "");
  // The resumed run's wall time includes the interrupted process's until its checkpoint,
  // which it wrote before its own summary (so no later than that summary's wall time).
  const std::string resumed = read_file(cut + "/summary.json");
  const double before = json_number(resumed, "wall_seconds_before");
  EXPECT_GT(before, 0.0) << resumed;
  EXPECT_LE(before, json_number(summary, "wall_seconds")) << summary << resumed;
  EXPECT_GT(json_number(resumed, "wall_seconds"), before) << resumed;
}

std::string case_name(const testing::TestParamInfo<Case>& i) { return i.param.name; }
INSTANTIATE_TEST_SUITE_P(Beds, Resume, testing::ValuesIn(kCases), case_name);
INSTANTIATE_TEST_SUITE_P(Beds, Interrupt, testing::Values(kCases[0], kCases[1]), case_name);

// Quiet steps (run.skip.quiet_steps, on by default): the sleeping bed of the "asleep" case,
// whose held steps with nothing moving send the services no message, against the same run
// with a message every step. The same bits in run.h5, bed.h5 and summary.json (compare_runs
// leaves out the count of quiet steps, as it does the message traffic), with checkpoints
// every 0.05 s, before each of which the services catch up; far fewer messages.
TEST(QuietSteps, ASleepingBedUnderAHeldGasGivesTheBitsOfAMessageEveryStep) {
  const Case& c = kCases[1];
  const std::string quiet = fresh_dir("quiet_on"), loud = fresh_dir("quiet_off");
  const Finished q = run_command(run_script() + " " + bed_args(c) + " --out " + quiet + " --threads 1", 300);
  ASSERT_EQ(q.status, 0) << q.output;
  const Finished l =
      run_command(run_script() + " " + bed_args(c) + " --set run.skip.quiet_steps=false --out " + loud + " --threads 1", 300);
  ASSERT_EQ(l.status, 0) << l.output;
  EXPECT_EQ(compare(quiet, loud), "");
  const std::string sq = read_file(quiet + "/summary.json"), sl = read_file(loud + "/summary.json");
  const double steps = json_number(sq, "coupling_steps"), held = json_number(sq, "fluid_steps_held", "skipped");
  const double quiet_steps = json_number(sq, "quiet_coupling_steps", "skipped");
  RecordProperty("quiet_steps", std::to_string(quiet_steps));
  EXPECT_GT(quiet_steps, 0.25 * steps) << sq;  // the bed sleeps from about 0.1 s of its 0.6 s
  EXPECT_LE(quiet_steps, held) << sq;          // every quiet step is a held one
  EXPECT_EQ(json_number(sl, "quiet_coupling_steps", "skipped"), 0.0) << sl;
  EXPECT_LT(json_number(sq, "messages_sent", "messaging"), json_number(sl, "messages_sent", "messaging") - 2.0 * quiet_steps)
      << sq;  // each quiet step saves the fluid's and the DEM's request (at least)
}

TEST(Resume, CtrlCStopsTheRunWithACheckpointNotAtOnce) {
  // Ctrl-C reaches scripts/run and the coupler together (one process group): the coupler
  // must count it once and stop after its step with a checkpoint.
  const std::string dir = fresh_dir("ctrl_c");
  BackgroundRun run(scene_path("falling_particle.yaml") + " --out " + dir + " --set run.duration=1000", dir + "/run.out");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "coupling steps", 60)) << read_file(dir + "/run.out");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const pid_t coupler = read_pid(dir + "/coupler.pid");
  ASSERT_EQ(kill(-run.pid(), SIGINT), 0);
  EXPECT_TRUE(gone(coupler, 30));
  const std::string summary = read_file(dir + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"interrupted\""), std::string::npos) << summary << read_file(dir + "/coupler.log");
  EXPECT_GT(json_number(summary, "written", "checkpoint"), 0.0) << summary;
  EXPECT_TRUE(plumbing::has_dataset(dir + "/checkpoint.h5", "/images/dem"));
}

TEST(Resume, TheFluidServiceInPythonResumesToo) {
  // The swap of the fluid solver (fluid_service/python/plug_flow_service.py) with
  // checkpoints: interrupted and resumed, the Python service's run matches the C++ service's
  // uninterrupted run bit for bit. 1.5 s of simulated time take about 3.5 s here, so the
  // interrupt half a second after the start lands in the run (0.3 s, 0.7 s of wall time,
  // had let an idle machine finish first).
  const std::string sets =
      " --set fluid.model=plug_flow --set gas.inflow_velocity=2.0 --set run.duration=1.5"
      " --set fluid.cells=[2,25,2] --set coupling.drag_law=di_felice --set output.frame_interval=0.1";
  const std::string cpp = fresh_dir("resume_plug_cpp"), py = fresh_dir("resume_plug_py");
  const std::string service = " --fluid-cmd '/usr/bin/python3 " + std::string(CGC_SOURCE_DIR) +
                              "/fluid_service/python/plug_flow_service.py --pb2-dir " + CGC_BINARY_DIR +
                              "/proto/python'";
  ASSERT_EQ(run_command(run_script() + " " + scene_path("falling_particle.yaml") + " --out " + cpp + sets, 300).status, 0);
  BackgroundRun run(scene_path("falling_particle.yaml") + " --out " + py + sets + service, py + "/run.out");
  ASSERT_TRUE(wait_for_text(py + "/coupler.log", "coupling steps", 120)) << read_file(py + "/run.out");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(kill(read_pid(py + "/coupler.pid"), SIGINT), 0);
  ASSERT_EQ(run.wait(60), 130) << read_file(py + "/run.out") << read_file(py + "/fluid.log");
  const Finished r = run_command(run_script() + " " + scene_path("falling_particle.yaml") + " --out " + py + sets +
                                     service + " --resume " + py,
                                 300);
  ASSERT_EQ(r.status, 0) << r.output << read_file(py + "/fluid.log");
  EXPECT_NE(r.output.find("resumed from the checkpoint"), std::string::npos) << r.output;
  EXPECT_EQ(compare(cpp, py), "");
}

TEST(Resume, ACheckpointOfAnotherSceneIsRefusedNamingTheKey) {
  const std::string dir = fresh_dir("other_scene");
  const std::string fp = scene_path("falling_particle.yaml") + " --set run.duration=0.02 --set run.checkpoint_interval=0.01";
  ASSERT_EQ(run_command(run_script() + " " + fp + " --out " + dir, 120).status, 0);
  const Finished other =
      run_command(run_script() + " " + fp + " --resume " + dir + " --set gas.density=1.0 --set run.duration=0.04", 60);
  EXPECT_EQ(other.status, 2) << other.output;
  EXPECT_NE(other.output.find("gas.density"), std::string::npos) << other.output;
  const Finished done = run_command(run_script() + " " + fp + " --resume " + dir, 60);
  EXPECT_EQ(done.status, 2) << "nothing left to run: " << done.output;
  EXPECT_NE(done.output.find("run.duration"), std::string::npos) << done.output;
  const std::string empty = fresh_dir("no_checkpoint");
  const Finished none = run_command(run_script() + " " + fp + " --resume " + empty, 60);
  EXPECT_EQ(none.status, 2) << none.output;
  EXPECT_NE(none.output.find("no checkpoint.h5"), std::string::npos) << none.output;
  // Longer, on: the resumed run goes on from the end of the first.
  const Finished longer = run_command(run_script() + " " + fp + " --resume " + dir + " --set run.duration=0.04", 120);
  EXPECT_EQ(longer.status, 0) << longer.output;
  const auto time = plumbing::read_dataset(dir + "/run.h5", "/series/time", "run.h5").values;
  ASSERT_EQ(time.size(), 41u);
  EXPECT_NEAR(time.back(), 0.04, 1e-12);
}

// A service that cannot read its image says why, and the coupler reports it: the gas of
// 110,592 cells (4.5 MB, two parts) with its format changed in checkpoint.h5; the fluid
// service refuses the first part and exits. (Where the refusal comes while the coupler
// is still sending later parts, its send fails and it reads the Error then: Links'
// last_word. That race is not made here; it was seen on the 2 mm bed's 30 MB image.)
TEST(Resume, AServiceRefusingItsImageSaysWhy) {
  const std::string dir = fresh_dir("other_format");
  const std::string tiny = std::string(CGC_SOURCE_DIR) + "/tests/process/tiny_bed.yaml" +
                           " --set run.duration=0.004 --set run.checkpoint_interval=0.002"
                           " --set output.frame_interval=0.004 --set fluid.cells=[32,108,32]"
                           " --set coupling.interval=5e-4";
  ASSERT_EQ(run_command(run_script() + " " + tiny + " --out " + dir, 120).status, 0);
  const std::string path = dir + "/checkpoint.h5";
  plumbing::CheckpointFile file = plumbing::read_checkpoint_file(path);
  ASSERT_EQ(file.text.count("fluid_format"), 1u);
  file.text["fluid_format"] = "fluid_service 0";
  plumbing::write_checkpoint_file(path, file);
  const Finished f = run_command(run_script() + " " + tiny + " --resume " + dir + " --set run.duration=0.006", 60);
  EXPECT_EQ(f.status, 1) << f.output;
  EXPECT_NE(f.output.find("fluid_service 0"), std::string::npos) << f.output;
  EXPECT_NE(f.output.find("failed: a checkpoint of layout"), std::string::npos) << f.output;
}

TEST(RunDirectory, ASecondRunIntoARunningRunsDirectoryIsRefused) {
  const std::string dir = fresh_dir("two_runs");
  BackgroundRun first(scene_path("falling_particle.yaml") + " --out " + dir + " --set run.duration=1000", dir + "/run.out");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "coupling steps", 60)) << read_file(dir + "/run.out");
  const std::string log_before = read_file(dir + "/dem.log");
  for (const char* mode : {"", " --overwrite"}) {
    const Finished second = run_command(
        run_script() + " " + scene_path("falling_particle.yaml") + " --out " + dir + mode + " --set run.duration=0.01", 60);
    EXPECT_EQ(second.status, 2) << second.output;
    EXPECT_NE(second.output.find("another run (pid " + std::to_string(read_pid(dir + "/coupler.pid"))),
              std::string::npos)
        << second.output;
  }
  EXPECT_EQ(read_file(dir + "/dem.log").substr(0, log_before.size()), log_before) << "the first run's logs were touched";
  ASSERT_EQ(kill(read_pid(dir + "/coupler.pid"), SIGTERM), 0);
  EXPECT_EQ(first.wait(30), 130) << read_file(dir + "/run.out");
  EXPECT_NE(read_file(dir + "/summary.json").find("\"status\": \"interrupted\""), std::string::npos);
  EXPECT_GT(plumbing::read_dataset(dir + "/run.h5", "/series/time", "run.h5").values.size(), 1u);
}

TEST(RunDirectory, AFinishedRunIsKeptUnlessOverwriteAndNeverMixedWithANewOne) {
  const std::string dir = fresh_dir("old_run");
  const std::string fp = scene_path("falling_particle.yaml") + " --out " + dir;
  ASSERT_EQ(run_command(run_script() + " " + fp + " --set run.duration=0.02", 120).status, 0);
  const std::string old_summary = read_file(dir + "/summary.json");
  const Finished again = run_command(run_script() + " " + fp + " --set run.duration=0.03", 60);
  EXPECT_EQ(again.status, 2) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  EXPECT_EQ(read_file(dir + "/summary.json"), old_summary);
  // Replaced: the old run's summary is gone the moment the new run starts, so that a new run
  // killed early leaves "running" beside its partial run.h5, never the old "ok".
  BackgroundRun replace(fp + " --overwrite --set run.duration=1000", dir + "/run.out");
  ASSERT_TRUE(wait_for_text(dir + "/summary.json", "\"status\": \"running\"", 60)) << read_file(dir + "/run.out");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "coupling steps", 60)) << read_file(dir + "/run.out");
  const pid_t coupler = read_pid(dir + "/coupler.pid");
  ASSERT_EQ(kill(coupler, SIGKILL), 0);
  EXPECT_EQ(replace.wait(30), 128 + SIGKILL);
  EXPECT_NE(read_file(dir + "/summary.json").find("\"status\": \"running\""), std::string::npos);
  EXPECT_EQ(read_file(dir + "/bed.h5"), "") << "the old run's bed.h5 was left beside the new run";
}

TEST(Output, AFullDiskStopsTheRunCleanlyWithItsOutputReadable) {
  // A 400 kB tmpfs fills within a second of frames every coupling step.
  const std::string dir = fresh_dir("full_disk");
  if (mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=400k") != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here (" << std::strerror(errno) << "; needs root)";
  struct Unmount {
    std::string d;
    ~Unmount() { umount2(d.c_str(), MNT_DETACH); }
  } unmount{dir};
  const std::string out = dir + "/run";
  const Finished f = run_command(run_script() + " " + std::string(CGC_SOURCE_DIR) +
                                     "/tests/process/tiny_bed.yaml --out " + out +
                                     " --set run.duration=1 --set output.frame_interval=0.001",
                                 120);
  EXPECT_EQ(f.status, 1) << f.output;
  EXPECT_NE(f.output.find("No space left on device"), std::string::npos) << f.output;
  EXPECT_NE(f.output.find(out), std::string::npos) << "the message names the file: " << f.output;
  const std::string summary = read_file(out + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("No space left on device"), std::string::npos) << summary;
  const auto time = plumbing::read_dataset(out + "/run.h5", "/series/time", "run.h5").values;
  EXPECT_GT(time.size(), 2u) << "run.h5 holds what was flushed before the disk filled";
  EXPECT_TRUE(plumbing::has_dataset(out + "/run.h5", "/frames/1/particles/position"));
}

}  // namespace
}  // namespace cgc::test
