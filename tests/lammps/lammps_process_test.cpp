// dem_lammps (dem.engine: lammps) through scripts/run, the real processes and sockets,
// against the native DEM on the paper's 6 mm bed (PAPER.md §4): the settled bed's packing
// and contacts, and the fixed bed's pressure gradient, on 1 and on 2 MPI ranks.
//
// LAMMPS is not bit-identical to dem_core, nor to itself across rank counts (its sums run
// in another order on each decomposition), so a settled bed is another realisation of the
// same random packing, and the tolerances are those of the physics, stated with each check.
#include <gtest/gtest.h>

#include <cmath>

#include "process.hpp"

namespace cgc::test {
namespace {

constexpr double kRhoG = 1.2, kEta = 1.8e-5, kD = 0.006, kRhoS = 1000.0;  // PAPER.md Table 1

/// Ergun (1952), as tests/process/bed_test.cpp: dp/dy at superficial velocity v0, porosity eps.
double ergun(double v0, double eps) {
  return (kRhoG * v0 * v0 / kD) * ((1.0 - eps) / (eps * eps * eps)) *
         (150.0 * kEta * (1.0 - eps) / (kRhoG * v0 * kD) + 1.75);
}

std::string lammps(int ranks) { return " --set dem.engine=lammps --dem-ranks " + std::to_string(ranks); }

/// scripts/run SCENE --out DIR ARGS; the run's summary.json.
std::string run(const std::string& scene, const std::string& out, const std::string& args, int limit = 600) {
  const Finished f = run_command(run_script() + " " + scene_path(scene) + " --out " + out + args, limit);
  EXPECT_EQ(f.status, 0) << f.output;
  return read_file(out + "/summary.json");
}

// The 6 mm bed in a quarter of its cross-section (0.05 x 0.05 m instead of 0.1 x 0.1 m, a
// quarter of its 10,374 grains, the same fill, height and lattice, the lattice's box 0.8 m
// tall to hold it), so that the three
// settles take CI a minute, not five: the packing, the contacts and the gradient compared
// are those of the same bed settled by each engine. One test, so that the native bed is
// settled once and every gradient starts from it.
const std::string kQuarter = " --set 'box.hi=[0.05, 0.8, 0.05]' --set particles.fill.count=2259";

TEST(LammpsEngine, SettlesTheSixMillimetreBedAndCarriesTheGasAsTheNativeDemDoes) {
  const std::string dir = fresh_dir("lammps_bed6");
  const std::string native = run("settle_6mm.yaml", dir + "/settle_native", kQuarter);
  const double phi_native = json_number(native, "bulk_packing_fraction");
  const double z_native = json_number(native, "mean_contacts");
  ASSERT_NE(native.find("\"settled\": true"), std::string::npos) << native;
  // The quarter bed packs as the whole bed (0.601 over its own height, bed_test.cpp) less the
  // looser layer at its side walls: a layer of about d/2 at 0.05 m walls takes about
  // 2 x (0.003 / 0.05) = 12% of the cross-section at some 20% lower packing, 2.4% off: about
  // 0.587 (measured: 0.584).
  EXPECT_GT(phi_native, 0.54) << native;
  EXPECT_LT(phi_native, 0.60) << native;
  for (int ranks : {1, 2}) {
    SCOPED_TRACE("settling on " + std::to_string(ranks) + " rank(s)");
    const std::string s = run("settle_6mm.yaml", dir + "/settle_lammps" + std::to_string(ranks), kQuarter + lammps(ranks));
    EXPECT_NE(s.find("\"settled\": true"), std::string::npos) << s;
    const double phi = json_number(s, "bulk_packing_fraction"), z = json_number(s, "mean_contacts");
    RecordProperty("packing_native", std::to_string(phi_native));
    RecordProperty("contacts_native", std::to_string(z_native));
    RecordProperty("packing_lammps_" + std::to_string(ranks), std::to_string(phi));
    RecordProperty("contacts_lammps_" + std::to_string(ranks), std::to_string(z));
    std::printf("settled quarter 6 mm bed: native packing %.4f, contacts %.3f; lammps on %d rank(s) %.4f, %.3f\n",
                phi_native, z_native, ranks, phi, z);
    // Against the native bed: the bulk packing of the same fill, settled by another code,
    // within 1.5% (the bed height is read off a rough surface of 6 mm grains over 0.2 m, a
    // surface of only 64 columns here, and a realisation moves it by a fraction of a
    // grain: 1 mm is 0.5%); contacts per grain within 3% (a random packing's coordination
    // moves by a few per cent with how much energy the grains keep while they settle, and
    // LAMMPS' dashpot lags: test_engine.cpp).
    EXPECT_NEAR(phi / phi_native, 1.0, 0.015) << s;
    EXPECT_NEAR(z / z_native, 1.0, 0.03) << s;
    // A settled bed: no grain pressed deeper than the native bed's deepest by 20%.
    EXPECT_LT(json_number(s, "max_overlap_ratio"), 1.2 * json_number(native, "max_overlap_ratio")) << s;
  }

  // The fixed bed under gas (bed_test.cpp's "below lift-off", 0.6 m/s, half of lift-off),
  // every engine from the native settled bed: the same porosity, the same gradient.
  const std::string bed = " --set particles.file=" + dir + "/settle_native/bed.h5 --set gas.inflow_velocity=0.6"
                          " --set run.duration=0.05 --set 'box.hi=[0.05, 0.3, 0.05]' --set 'fluid.cells=[5, 30, 5]'";
  const std::string ref = run("bed_6mm.yaml", dir + "/low_native", bed);
  const double g_native = json_number(ref, "dpdy_mean"), eps = json_number(ref, "bed_porosity");
  for (int ranks : {1, 2}) {
    SCOPED_TRACE("the fixed bed on " + std::to_string(ranks) + " rank(s)");
    const std::string s = run("bed_6mm.yaml", dir + "/low_lammps" + std::to_string(ranks), bed + lammps(ranks));
    const double g = json_number(s, "dpdy_mean");
    RecordProperty("dpdy_lammps_" + std::to_string(ranks), std::to_string(g));
    std::printf("fixed bed at 0.6 m/s: dp/dy native %.2f, lammps on %d rank(s) %.2f Pa/m, Ergun %.2f Pa/m\n", g_native,
                ranks, g, ergun(0.6, eps));
    // The gas sees the porosity, which the grains hardly change in a fixed bed over 0.05 s
    // (they creep at under 1 mm/s: 50 um, 1% of a diameter): the same gradient within 1%.
    EXPECT_NEAR(g / g_native, 1.0, 0.01) << s;
    EXPECT_NEAR(json_number(s, "bed_porosity"), eps, 1e-3) << s;
    // and Ergun at the bed's porosity within 10%, the bound of bed_test.cpp.
    EXPECT_NEAR(g / ergun(0.6, eps), 1.0, 0.10) << s;
    EXPECT_LT(json_number(s, "rms_speed_mean"), 5e-3) << s;
  }

  // Above lift-off (bed_test.cpp's 1.6 m/s, 1.2 x lift-off) for 0.6 s: the gas carries the
  // bed's weight per height, (1 - eps)(rho_s - rho_g) g at the settled porosity, within that
  // test's 15% (the bed lifts and expands; the side walls carry a little of it), on every
  // engine; and each engine's mean gradient is the native one's within twice their combined
  // standard error (the grains' paths part after a few collisions: only the statistics can
  // agree).
  const std::string high = " --set particles.file=" + dir + "/settle_native/bed.h5 --set gas.inflow_velocity=1.6"
                           " --set run.duration=0.6 --set 'box.hi=[0.05, 0.3, 0.05]' --set 'fluid.cells=[5, 30, 5]'";
  const std::string fluid_native = run("bed_6mm.yaml", dir + "/high_native", high);
  const double weight = (1.0 - eps) * (kRhoS - kRhoG) * 9.81;
  const double g_fluid = json_number(fluid_native, "dpdy_mean"), se_native = json_number(fluid_native, "dpdy_sem");
  EXPECT_NEAR(g_fluid / weight, 1.0, 0.15) << fluid_native;
  EXPECT_GT(json_number(fluid_native, "bed_height_growth"), 0.0) << fluid_native;
  for (int ranks : {1, 2}) {
    SCOPED_TRACE("the fluidised bed on " + std::to_string(ranks) + " rank(s)");
    const std::string s = run("bed_6mm.yaml", dir + "/high_lammps" + std::to_string(ranks), high + lammps(ranks));
    const double g = json_number(s, "dpdy_mean"), se = json_number(s, "dpdy_sem");
    std::printf("fluidised bed at 1.6 m/s: dp/dy native %.1f +- %.1f, lammps on %d rank(s) %.1f +- %.1f Pa/m, weight %.1f Pa/m\n",
                g_fluid, se_native, ranks, g, se, weight);
    EXPECT_NEAR(g / weight, 1.0, 0.15) << s;
    EXPECT_GT(json_number(s, "bed_height_growth"), 0.0) << s;
    EXPECT_LT(std::abs(g - g_fluid), 2.0 * std::hypot(se, se_native)) << s;
  }
}

// Scenes the engine cannot run are refused at the handshake, naming the key (exit 2), and
// a DEM that breaks stops the run naming it (exit 1).
TEST(LammpsEngine, RefusesWhatItCannotRunAndAFailureStopsTheRun) {
  const std::string dir = fresh_dir("lammps_refusals");
  const std::string tiny = std::string(CGC_SOURCE_DIR) + "/tests/process/tiny_bed.yaml";
  auto refused = [&](const std::string& name, const std::string& args, const std::string& key) {
    const Finished f = run_command(run_script() + " " + tiny + " --out " + dir + "/" + name + lammps(2) + args, 120);
    EXPECT_EQ(f.status, 2) << f.output;
    EXPECT_NE(f.output.find(key), std::string::npos) << f.output;
  };
  refused("sleep", " --set run.skip.sleep=true", "run.skip.sleep: needs a DEM that offers 'sleep'");
  refused("drag", " --set coupling.linearised_drag=true", "coupling.linearised_drag");
  refused("open_top", " --set dem.walls.y_max=false", "dem.walls.y_max: needs a DEM that offers 'open_faces'");
  refused("checkpoint", " --set run.checkpoint_interval=0.01", "run.checkpoint_interval");
  refused("sizes", " --set particles.fill.diameter=0.005 --set 'particles.list=[{diameter: 0.006, position: [0.015, 0.08, 0.015]}]'",
          "particles: the lammps engine needs particles of one radius and density");
  const Finished typo = run_command(run_script() + " " + tiny + " --out " + dir + "/typo --set dem.engine=lamps", 60);
  EXPECT_EQ(typo.status, 2);
  EXPECT_NE(typo.output.find("dem.engine: 'lamps' is not one of native, lammps"), std::string::npos) << typo.output;

  // Rank 0 answers its first Advance with bytes that are no envelope (CGCOSIM_TEST_FAULT,
  // service_loop.cpp): the coupler stops the run naming the DEM, exit 1, and mpirun ends.
  const std::string trigger = dir + "/now";
  write_file(trigger, "");
  const Finished f = run_command("env CGCOSIM_TEST_FAULT=dem:garbage:" + trigger + " " + run_script() + " " + tiny +
                                     " --out " + dir + "/garbage" + lammps(2), 120);
  EXPECT_EQ(f.status, 1) << f.output;
  EXPECT_NE(f.output.find("dem_service (dem_lammps"), std::string::npos) << f.output;
  EXPECT_NE(read_file(dir + "/garbage/summary.json").find("\"status\": \"failed\""), std::string::npos);
}

}  // namespace
}  // namespace cgc::test
