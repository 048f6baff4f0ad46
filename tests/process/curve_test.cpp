// CURVE with real processes over real tcp sockets on 127.0.0.1 (CURVE forced on by
// --keys): with the right keys the run is bit-identical to the ipc run; a service with the
// wrong key, or none, is refused, and the coupler's log and summary.json say who.
#include <gtest/gtest.h>
#include <signal.h>

#include <thread>

#include "process.hpp"

namespace cgc::test {
namespace {

const std::string kScene = "falling_particle.yaml";
const std::string kShort = " --set run.duration=0.05";

/// Key pairs made by scripts/keys in a fresh directory.
std::string make_keys(const std::string& name) {
  const std::string dir = fresh_dir(name);
  const Finished f = run_command(script("keys") + " " + dir + "/keys", 60);
  EXPECT_EQ(f.status, 0) << f.output;
  return dir + "/keys";
}

TEST(CurveRun, OverTcpWithKeysIsBitIdenticalToTheIpcRun) {
  const std::string keys = make_keys("curve_keys");
  const std::string ipc = fresh_dir("curve_ipc"), tcp = fresh_dir("curve_tcp");
  const Finished a = run_command(run_script() + " " + scene_path(kScene) + " --out " + ipc + kShort, 120);
  ASSERT_EQ(a.status, 0) << a.output;
  const std::string ep = "tcp://127.0.0.1:" + std::to_string(free_tcp_port());
  const Finished b = run_command(
      run_script() + " " + scene_path(kScene) + " --out " + tcp + kShort + " --endpoint " + ep + " --keys " + keys, 120);
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_NE(b.output.find("listening on " + ep), std::string::npos) << b.output;
  const Finished same = run_command(script("compare_runs") + " " + ipc + " " + tcp, 60);
  EXPECT_EQ(same.status, 0) << same.output;
}

struct Refusal {
  const char* name;
  bool with_key;        ///< the dem holds a key (a stranger's) or none
  const char* message;  ///< in the coupler's log and summary.json
};

class CurveRefusal : public testing::TestWithParam<Refusal> {};

TEST_P(CurveRefusal, AServiceWithoutTheRightKeyIsRefusedAndNamed) {
  const Refusal& r = GetParam();
  const std::string keys = make_keys(std::string("refuse_keys_") + r.name);
  const std::string dir = fresh_dir(std::string("refuse_") + r.name);
  // The dem's directory: the coupler's public key, and a secret key the coupler was not given.
  const std::string other = make_keys(std::string("refuse_other_") + r.name);
  run_command("mkdir -p " + dir + "/dem_keys && cp " + keys + "/coupler.pub " + other + "/dem.key " + dir + "/dem_keys/");
  const std::string stranger = read_file(other + "/dem.pub").substr(0, 40);
  const std::string ep = "tcp://127.0.0.1:" + std::to_string(free_tcp_port());
  const std::string bin = CGC_BINARY_DIR;
  BackgroundRun coupler("exec " + coupler_exe() + " " + scene_path(kScene) + " --out " + dir + " --endpoint " + ep +
                            " --keys " + keys + kShort,
                        dir + "/coupler.log", true);
  // A service that the coupler stopped before their handshake was done waits for its Setup
  // as long as --timeout says.
  BackgroundRun fluid("exec " + bin + "/fluid_service/fluid_service --timeout 10 --connect " + ep + " --keys " + keys,
                      dir + "/fluid.log", true);
  BackgroundRun dem("exec " + bin + "/dem_service/dem_service --timeout 10 --connect " + ep +
                        (r.with_key ? " --keys " + dir + "/dem_keys" : std::string()),
                    dir + "/dem.log", true);
  const int status = coupler.wait(60.0);
  const std::string log = read_file(dir + "/coupler.log");
  ASSERT_EQ(status, 1) << log;
  const std::string summary = read_file(dir + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  for (const std::string& text : {std::string(r.message), std::string("refused a client")}) {
    EXPECT_NE(log.find(text), std::string::npos) << log;
    EXPECT_NE(summary.find(text), std::string::npos) << summary;
  }
  if (r.with_key) {  // the stranger's public key is named, and the dem hears it was refused
    EXPECT_NE(log.find(stranger), std::string::npos) << log;
    EXPECT_EQ(dem.wait(30.0), 1);
    EXPECT_NE(read_file(dir + "/dem.log").find("the coupler refused this service's key"), std::string::npos)
        << read_file(dir + "/dem.log");
  }
  // The services stop by themselves (told by Shutdown, or at their --timeout).
  EXPECT_GE(fluid.wait(30.0), 0) << read_file(dir + "/fluid.log");
  EXPECT_GE(dem.wait(30.0), 0) << read_file(dir + "/dem.log");
}

INSTANTIATE_TEST_SUITE_P(Keys, CurveRefusal,
                         testing::Values(Refusal{"wrong_key", true, "a client at 127.0.0.1 with the public key "},
                                         Refusal{"no_key", false, "without CURVE keys"}),
                         [](const testing::TestParamInfo<Refusal>& i) { return std::string(i.param.name); });

TEST(CurveRun, PlaintextTcpOffLoopbackIsRefusedWithHowToMakeKeys) {
  const std::string dir = fresh_dir("plain_off_loopback");
  const Finished c = run_command(coupler_exe() + " " + scene_path(kScene) + " --out " + dir + " --endpoint 'tcp://0.0.0.0:5555'", 30);
  EXPECT_EQ(c.status, 2) << c.output;
  EXPECT_NE(c.output.find("scripts/keys"), std::string::npos) << c.output;
  const Finished s = run_command(std::string(CGC_BINARY_DIR) + "/dem_service/dem_service --connect tcp://192.0.2.1:5555", 30);
  EXPECT_EQ(s.status, 2) << s.output;
  EXPECT_NE(s.output.find("scripts/keys"), std::string::npos) << s.output;
}

}  // namespace
}  // namespace cgc::test
