// The recorder (app/recorder.hpp): series rows, a frame, bed.h5 and summary.json written
// and read back, the summary's statistics against numbers computed here.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/link_messages.hpp"
#include "app/recorder.hpp"
#include "plumbing/h5.hpp"
#include "scene_fixture.hpp"

namespace cgc::coupler {
namespace {

namespace wire = cgcosim::wire;

std::string fresh_dir() {
  const std::string d = ::testing::TempDir() + "cgc_recorder_" + std::to_string(getpid());
  std::system(("rm -rf '" + d + "' && mkdir -p '" + d + "'").c_str());
  return d;
}

TEST(Recorder, SeriesFramesBedAndSummaryReadBack) {
  const Scene scene = testing::small_scene({"output.track=[1]"});
  CouplerState s = testing::state_of(scene);
  s.total_mass = 2.0;
  const std::string dir = fresh_dir();
  Recorder rec(scene, dir);
  rec.start();
  const TimeBase time{1e-4, 10};  // coupling steps of 1 ms
  rec.set_time(time, 30);
  // A pressure falling by 100 Pa/m, then by 200 and 300: the probe gradient follows.
  const Grid grid{2, 4, 2, scene.box_lo, scene.box_hi};
  for (int step = 0; step <= 3; ++step) {
    s.tick = 10 * step;
    s.coupling_steps = static_cast<std::size_t>(step);
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 2; ++i)
          s.gas.pressure[grid.index(i, j, k)] = -100.0 * (step + 1) * (j + 0.5) * 0.02;
    // Every particle at speed sqrt(0.01 step), so that the rms speed is that whatever
    // the masses; a kinetic energy with spin in it that the rms speed leaves out.
    const double u = std::sqrt(0.01 * step);
    s.particles.velocity = {{u, 0, 0}, {0, -u, 0}, {0, 0.6 * u, 0.8 * u}};
    s.particles.kinetic_energy = 1.0 + step;
    s.particles.position[2].y = 0.05 + 0.001 * step;
    const std::vector<Vec3> force(3, Vec3{0, 0.5 * step, 0});
    rec.record(s, force);
  }
  s.particles.angular_velocity = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  rec.write_frame(s);
  rec.write_bed(s);
  RunReport report;
  report.dem.compute_seconds = 0.5;
  report.porosity_scheme = "divided";
  rec.finish(s, report);

  const std::string h5 = dir + "/run.h5";
  const auto dpdy = plumbing::read_dataset(h5, "/series/bed_pressure_gradient", "run.h5").values;
  ASSERT_EQ(dpdy.size(), 4u);
  for (int step = 0; step <= 3; ++step) EXPECT_NEAR(dpdy[step], 100.0 * (step + 1), 1e-9);
  // Over the domain: from the centres at 0.01 m to those at 0.07 m.
  const auto drop = plumbing::read_dataset(h5, "/series/bed_pressure_drop", "run.h5").values;
  ASSERT_EQ(drop.size(), 4u);
  for (int step = 0; step <= 3; ++step) EXPECT_NEAR(drop[step], 6.0 * (step + 1), 1e-9);
  const auto t = plumbing::read_dataset(h5, "/series/time", "run.h5").values;
  EXPECT_EQ(t, (std::vector<double>{0.0, 1e-3, 2e-3, 3e-3}));
  const auto f = plumbing::read_dataset(h5, "/series/particle_1/fluid_force", "run.h5");
  EXPECT_EQ(f.dims, (std::vector<std::uint64_t>{4, 3}));
  EXPECT_EQ(f.values[3 * 3 + 1], 1.5);
  EXPECT_EQ(plumbing::read_dataset(h5, "/frames/0/particles/radius", "run.h5").values.size(), 3u);
  EXPECT_EQ(plumbing::read_attribute(h5, "scene_hash"), scene.hash);

  const auto w =
      plumbing::read_dataset(dir + "/bed.h5", "/particles/angular_velocity", "bed.h5").values;
  EXPECT_EQ(w[7], 8.0);
  // A scene that starts from the bed gives the DEM its spins back.
  const Scene again =
      testing::small_scene({"particles.list=[]", "particles.file=" + dir + "/bed.h5"});
  ASSERT_EQ(again.particles.size(), 3u);
  EXPECT_EQ(again.particles[2].angular_velocity, (Vec3{7, 8, 9}));
  wire::DemSetup d;
  messages::dem_setup(again, &d);
  EXPECT_EQ(d.angular_velocity(4), 5.0);

  std::ifstream in(dir + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["scene_hash"], scene.hash);
  EXPECT_EQ(j["result_hash"], scene.result_hash);
  EXPECT_EQ(j["coupling_steps"], 3);
  EXPECT_EQ(j["dem_time_step"], 1e-4);
  // Second half of 3 ms: the rows at 2 and 3 ms (gradients 300, 400).
  EXPECT_NEAR(j["dpdy_mean"].get<double>(), 350.0, 1e-9);
  EXPECT_NEAR(j["dpdy_std"].get<double>(), std::sqrt(2.0 * 50.0 * 50.0), 1e-9);
  EXPECT_NEAR(j["pressure_drop_mean"].get<double>(), 21.0, 1e-9);  // drops 18, 24
  EXPECT_NEAR(j["pressure_drop_std"].get<double>(), std::sqrt(2.0 * 3.0 * 3.0), 1e-9);
  EXPECT_NEAR(j["rms_speed_mean"].get<double>(), 0.5 * (std::sqrt(0.02) + std::sqrt(0.03)), 1e-12);
  EXPECT_EQ(j["coupling"]["porosity_scheme"], "divided");
  EXPECT_NEAR(j["per_step_ms"]["dem"].get<double>(), 0.5 * 1e3 / 3, 1e-9);
  EXPECT_EQ(j["tracked"]["1"]["fine_diameter"], 0.003);
  EXPECT_NEAR(j["bed_height_growth"].get<double>(), 0.0, 0.0);
}

// A finished run is kept (scripts/sweep, scripts/study) by its scene's result hash: the thread
// counts, timeouts and checkpoint interval change no result, every other key does; a resumed
// run may also take another duration.
TEST(Scene, TheResultHashLeavesOutOnlyWhatCannotChangeTheResults) {
  const Scene plain = testing::small_scene();
  EXPECT_EQ(plain.result_hash, plain.hash);  // none of those keys set: the same text
  const Scene threads = testing::small_scene({"dem.threads=1", "fluid.threads=3", "run.step_timeout=100",
                                              "run.connect_timeout=50", "run.checkpoint_interval=0.005"});
  EXPECT_NE(threads.hash, plain.hash);
  EXPECT_EQ(threads.result_hash, plain.result_hash);
  EXPECT_EQ(threads.resume_hash, plain.resume_hash);
  const Scene longer = testing::small_scene({"run.duration=0.02"});
  EXPECT_NE(longer.result_hash, plain.result_hash);
  EXPECT_EQ(longer.resume_hash, plain.resume_hash);
  for (const char* set : {"gas.viscosity=3.6e-5", "coupling.interval=5e-4", "dem.time_step_fraction=0.02"}) {
    const Scene other = testing::small_scene({set});
    EXPECT_NE(other.result_hash, plain.result_hash) << set;
    EXPECT_NE(other.resume_hash, plain.resume_hash) << set;
  }
}

TEST(Recorder, TheRmsSpeedIsOfTheGrainsInTheBoxAndLeavesTheirSpinOut) {
  // Three grains of the small scene (their masses from its diameters and densities):
  // one at rest, one at 0.3 m/s, and one that left the box (volume 0) at 5 m/s, which
  // keeps that velocity in the arrays; spin in the kinetic energy. Expected: the
  // mass-weighted rms of the two in the box, sqrt(m_1 0.09 / (m_0 + m_1)).
  const Scene scene = testing::small_scene({});
  CouplerState s = testing::state_of(scene);
  ASSERT_EQ(s.particles.velocity.size(), 3u);
  s.particles.velocity = {{0, 0, 0}, {0, 0.3, 0}, {5, 0, 0}};
  s.particles.kinetic_energy = 100.0;
  s.volume[2] = 0.0;
  const double m0 = s.density[0] * 3.14159265358979323846 / 6.0 * std::pow(2.0 * s.particles.radius[0], 3);
  const double m1 = s.density[1] * 3.14159265358979323846 / 6.0 * std::pow(2.0 * s.particles.radius[1], 3);
  EXPECT_NEAR(Recorder::rms_speed(s), std::sqrt(m1 * 0.09 / (m0 + m1)), 1e-12);
}

}  // namespace
}  // namespace cgc::coupler
