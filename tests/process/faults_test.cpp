// Faults with the default settings: a service that dies, is stopped, hangs in a busy loop,
// sends garbage or speaks another protocol version stops the run cleanly within 5 s with a
// message naming it (process, pid, host, what happened), exit 1, readable output and no
// orphans; a coupler that dies or is stopped makes the services exit by themselves.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <thread>
#include <zmq.hpp>

#include "plumbing/h5.hpp"
#include "plumbing/transport.hpp"
#include "process.hpp"

namespace cgc::test {
namespace {

pid_t read_pid(const std::string& path) { return static_cast<pid_t>(std::atol(read_file(path).c_str())); }

// The bound from a fault to a clean stop with the default settings, and what a
// loaded CI machine may add to it. The measured figure is recorded (RecordProperty).
constexpr double kCleanStopBound = 5.0;
constexpr double kLoadMargin = 2.0;

enum class How { kKill, kStop, kHang, kGarbage };

struct Fault {
  const char* service;  ///< "dem" or "fluid"
  How how;              ///< SIGKILL; SIGSTOP; a busy loop or garbage (CGCOSIM_TEST_FAULT)
  const char* message;  ///< what the coupler must say after naming the service
};

const char* name_of(How h) {
  switch (h) {
    case How::kKill: return "dies";
    case How::kStop: return "is_stopped";
    case How::kHang: return "hangs";
    case How::kGarbage: return "sends_garbage";
  }
  return "";
}

class ServiceFault : public testing::TestWithParam<Fault> {};

TEST_P(ServiceFault, RunStopsCleanlyWithinTheBoundNamingTheService) {
  const Fault& fault = GetParam();
  const std::string dir = fresh_dir(std::string("fault_") + fault.service + "_" + name_of(fault.how));
  const std::string trigger = dir + "/fault_now";
  // A busy loop or garbage, played by the service itself once `trigger` exists.
  if (fault.how == How::kHang || fault.how == How::kGarbage)
    setenv("CGCOSIM_TEST_FAULT",
           (std::string(fault.service) + (fault.how == How::kHang ? ":hang:" : ":garbage:") + trigger).c_str(), 1);
  // Long enough never to finish by itself; every deadline at its default.
  BackgroundRun run(scene_path("falling_particle.yaml") + " --out " + dir +
                        " --set run.duration=1000 --set output.frame_interval=0.01",
                    dir + "/run.out");
  unsetenv("CGCOSIM_TEST_FAULT");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "fluid_service (", 60)) << read_file(dir + "/run.out");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "dem_service (", 60)) << read_file(dir + "/run.out");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // well into the coupling loop
  const pid_t victim = read_pid(dir + "/" + fault.service + ".pid");
  const pid_t other = read_pid(dir + "/" + (std::string(fault.service) == "dem" ? "fluid" : "dem") + ".pid");
  const pid_t coupler = read_pid(dir + "/coupler.pid");
  ASSERT_GT(victim, 0);
  const auto t0 = std::chrono::steady_clock::now();
  if (fault.how == How::kKill) {
    ASSERT_EQ(kill(victim, SIGKILL), 0);
  }
  if (fault.how == How::kStop) {
    ASSERT_EQ(kill(victim, SIGSTOP), 0);
  }
  if (fault.how == How::kHang || fault.how == How::kGarbage) write_file(trigger, "now\n");

  const int status = run.wait(60.0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("seconds_to_clean_stop", std::to_string(took));
  std::cout << "[ measured ] " << fault.service << " " << name_of(fault.how) << ": clean stop " << took
            << " s after the fault\n";
  ASSERT_EQ(status, 1) << "still running or wrong status after " << took << " s\n" << read_file(dir + "/run.out");
  EXPECT_LT(took, kCleanStopBound + kLoadMargin) << read_file(dir + "/run.out");

  const std::string log = read_file(dir + "/coupler.log");
  const std::string who = std::string(fault.service) + "_service (" + fault.service + "_service 0.1.0, pid " +
                          std::to_string(victim) + " on ";
  EXPECT_NE(log.find(who), std::string::npos) << "the process, its pid and host are not named\n" << log;
  EXPECT_NE(log.find(fault.message), std::string::npos) << log;
  const std::string summary = read_file(dir + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find(fault.message), std::string::npos) << summary;
  // The output written so far is readable.
  const auto time = plumbing::read_dataset(dir + "/run.h5", "/series/time", "run.h5").values;
  EXPECT_GT(time.size(), 1u);
  // No orphans: scripts/run has killed what was left (allow a killed process a moment to go).
  for (pid_t p : {victim, other, coupler}) {
    for (int i = 0; i < 40 && alive(p); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_FALSE(alive(p)) << "pid " << p << " still alive";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Services, ServiceFault,
    testing::Values(Fault{"dem", How::kKill, ") died at t = "},
                    Fault{"fluid", How::kKill, ") died at t = "},
                    Fault{"dem", How::kStop, ") stopped answering"},
                    Fault{"fluid", How::kStop, ") stopped answering"},
                    Fault{"dem", How::kHang, ") stopped answering: no answer for 3"},
                    Fault{"fluid", How::kHang, ") stopped answering: no answer for 3"},
                    Fault{"dem", How::kGarbage, "invalid message from dem_service"},
                    Fault{"fluid", How::kGarbage, "invalid message from fluid_service"}),
    [](const testing::TestParamInfo<Fault>& i) { return std::string(i.param.service) + "_" + name_of(i.param.how); });

// The coupler killed (or stopped): the services, started by hand here rather than by
// scripts/run (which would stop them), notice it and exit by themselves.
class CouplerFault : public testing::TestWithParam<int> {};

TEST_P(CouplerFault, ServicesExitByThemselvesWithinTheBound) {
  const int signal = GetParam();
  const std::string dir = fresh_dir(std::string("coupler_") + (signal == SIGKILL ? "dies" : "is_stopped"));
  const std::string ep = "ipc://" + dir + "/c.sock";
  const std::string bin = CGC_BINARY_DIR;
  BackgroundRun coupler("exec " + coupler_exe() + " " + scene_path("falling_particle.yaml") + " --out " + dir +
                            " --endpoint " + ep + " --set run.duration=1000",
                        dir + "/coupler.log", true);
  BackgroundRun dem("exec " + bin + "/dem_service/dem_service --connect " + ep, dir + "/dem.log", true);
  BackgroundRun fluid("exec " + bin + "/fluid_service/fluid_service --connect " + ep, dir + "/fluid.log", true);
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "fluid_service (", 60)) << read_file(dir + "/coupler.log");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "dem_service (", 60)) << read_file(dir + "/coupler.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(kill(coupler.pid(), signal), 0);
  const int dem_status = dem.wait(60.0), fluid_status = fluid.wait(60.0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("seconds_to_clean_stop", std::to_string(took));
  std::cout << "[ measured ] coupler " << (signal == SIGKILL ? "dies" : "is stopped") << ": both services gone "
            << took << " s after\n";
  EXPECT_EQ(dem_status, 1) << read_file(dir + "/dem.log");
  EXPECT_EQ(fluid_status, 1) << read_file(dir + "/fluid.log");
  EXPECT_LT(took, kCleanStopBound + kLoadMargin);
  for (const char* s : {"/dem.log", "/fluid.log"})
    EXPECT_NE(read_file(dir + s).find("the coupler is gone"), std::string::npos) << read_file(dir + s);
  kill(coupler.pid(), SIGKILL);  // a stopped coupler stays so; the test ends it
  EXPECT_EQ(coupler.wait(10.0), 128 + SIGKILL);
}

// scripts/run while it handles a service's exit: it gives the coupler time to notice, and
// the coupler dies meanwhile. Bash reaps the coupler by itself then, and `wait -n` answered
// "no such job" for it at once and for ever: scripts/run spun and never ended (seen as the
// checkpoint test's killed run hanging on a loaded machine). The coupler is stopped first
// so that it cannot notice the lost service and end the run the usual way.
TEST(ScriptsRun, ACouplerThatDiesWhileAServiceExitIsHandledEndsTheRun) {
  const std::string dir = fresh_dir("coupler_dies_late");
  BackgroundRun run(scene_path("falling_particle.yaml") + " --out " + dir + " --set run.duration=1000",
                    dir + "/run.out");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "fluid_service (", 60)) << read_file(dir + "/run.out");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "dem_service (", 60)) << read_file(dir + "/run.out");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const pid_t coupler = read_pid(dir + "/coupler.pid"), dem = read_pid(dir + "/dem.pid");
  ASSERT_EQ(kill(coupler, SIGSTOP), 0);
  ASSERT_EQ(kill(dem, SIGKILL), 0);  // scripts/run reports it and waits for the coupler
  ASSERT_TRUE(wait_for_text(dir + "/run.out", "dem_service exited", 10)) << read_file(dir + "/run.out");
  ASSERT_EQ(kill(coupler, SIGKILL), 0);  // the fluid service then leaves by itself
  EXPECT_EQ(run.wait(30.0), 128 + SIGKILL) << read_file(dir + "/run.out");
}

INSTANTIATE_TEST_SUITE_P(Coupler, CouplerFault, testing::Values(SIGKILL, SIGSTOP),
                         [](const testing::TestParamInfo<int>& i) {
                           return std::string(i.param == SIGKILL ? "dies" : "is_stopped");
                         });

TEST(Handshake, AnotherProtocolVersionIsRefusedWithAnError) {
  const std::string dir = fresh_dir("version");
  const std::string endpoint = "ipc://" + dir + "/c.sock";
  Finished coupler;
  std::thread t([&] {
    coupler = run_command(coupler_exe() + " " + scene_path("falling_particle.yaml") + " --out " + dir +
                              " --endpoint " + endpoint + " --set run.connect_timeout=20",
                          60);
  });
  zmq::socket_t raw(plumbing::context(), zmq::socket_type::dealer);
  raw.set(zmq::sockopt::routing_id, "dem");
  raw.set(zmq::sockopt::linger, 0);
  raw.set(zmq::sockopt::rcvtimeo, 15000);
  raw.connect(endpoint);  // ZeroMQ retries until the coupler has bound
  plumbing::Envelope hello;
  const std::uint32_t other = plumbing::kProtocolVersion + 1;  // a version this build does not speak
  hello.set_protocol_version(other);
  hello.set_sequence(1);
  hello.mutable_hello()->set_role(cgcosim::wire::ROLE_DEM);
  raw.send(zmq::buffer(hello.SerializeAsString()));
  zmq::message_t reply;
  const bool got = raw.recv(reply).has_value();
  t.join();
  ASSERT_TRUE(got) << "no answer to a Hello of another version";
  plumbing::Envelope e;
  ASSERT_TRUE(e.ParseFromArray(reply.data(), static_cast<int>(reply.size())));
  ASSERT_TRUE(e.has_error());
  EXPECT_NE(e.error().message().find("protocol version " + std::to_string(other)), std::string::npos)
      << e.error().message();
  EXPECT_EQ(coupler.status, 1) << coupler.output;
  EXPECT_NE(coupler.output.find("refused dem"), std::string::npos) << coupler.output;
}

}  // namespace
}  // namespace cgc::test

namespace cgc::test {
namespace {

TEST(Transport, ThreeProcessesOverTcpLoopback) {
  // The same run as over ipc://, with the services given only a tcp:// endpoint, as on
  // separate machines.
  const std::string dir = fresh_dir("tcp");
  const std::string ep = "tcp://127.0.0.1:" + std::to_string(free_tcp_port());
  const std::string bin = CGC_BINARY_DIR;
  const Finished f = run_command(
      "sh -c '" + coupler_exe() + " " + scene_path("falling_particle.yaml") + " --out " + dir +
          " --endpoint " + ep + " --set run.duration=0.05 & c=$!; " + bin + "/dem_service/dem_service --connect " + ep +
          " & " + bin + "/fluid_service/fluid_service --connect " + ep + " & wait $c; s=$?; wait; exit $s'",
      120);
  EXPECT_EQ(f.status, 0) << f.output;
  EXPECT_NE(f.output.find("listening on " + ep), std::string::npos) << f.output;
  const auto time = plumbing::read_dataset(dir + "/run.h5", "/series/time", "run.h5").values;
  ASSERT_FALSE(time.empty());
  EXPECT_NEAR(time.back(), 0.05, 1e-12);
}

}  // namespace
}  // namespace cgc::test
