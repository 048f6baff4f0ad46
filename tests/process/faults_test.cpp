// Faults: a service that dies, hangs, or speaks another protocol version stops the run
// cleanly with a message naming it, a non-zero exit, readable output and no orphans.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <thread>
#include <zmq.hpp>

#include "plumbing/h5.hpp"
#include "plumbing/transport.hpp"
#include "process.hpp"

namespace cgc::test {
namespace {

pid_t read_pid(const std::string& path) { return static_cast<pid_t>(std::atol(read_file(path).c_str())); }

struct Fault {
  const char* service;  ///< "dem" or "fluid"
  int signal;           ///< SIGKILL: dies; SIGSTOP: hangs
  const char* message;  ///< what the coupler must say
};

class ServiceFault : public testing::TestWithParam<Fault> {};

TEST_P(ServiceFault, RunStopsCleanlyNamingTheService) {
  const Fault& fault = GetParam();
  const std::string dir = fresh_dir(std::string("fault_") + fault.service + std::to_string(fault.signal));
  // Long enough never to finish by itself; a 2 s step deadline so that a hang shows soon.
  BackgroundRun run(scene_path("falling_particle.yaml") + " --out " + dir +
                        " --set run.duration=1000 --set run.step_timeout=2 --set output.frame_interval=0.01",
                    dir + "/run.out");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "fluid_service (", 60)) << read_file(dir + "/run.out");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "dem_service (", 60)) << read_file(dir + "/run.out");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // well into the coupling loop
  const pid_t victim = read_pid(dir + "/" + fault.service + ".pid");
  const pid_t other = read_pid(dir + "/" + (std::string(fault.service) == "dem" ? "fluid" : "dem") + ".pid");
  const pid_t coupler = read_pid(dir + "/coupler.pid");
  ASSERT_GT(victim, 0);
  ASSERT_EQ(kill(victim, fault.signal), 0);
  const auto t0 = std::chrono::steady_clock::now();

  // "Within a few seconds": a death is seen at once (the socket closes), a hang after the
  // 2 s deadline. 20 s leaves room for a loaded CI machine without allowing a hang.
  const int status = run.wait(20.0);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("seconds_to_stop", std::to_string(took));
  ASSERT_EQ(status, 1) << "still running or wrong status after " << took << " s\n" << read_file(dir + "/run.out");

  const std::string log = read_file(dir + "/coupler.log");
  EXPECT_NE(log.find(fault.message), std::string::npos) << log;
  EXPECT_NE(read_file(dir + "/summary.json").find("\"status\": \"failed\""), std::string::npos);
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
    testing::Values(Fault{"dem", SIGKILL, "dem_service (dem_service 0.1.0"},
                    Fault{"fluid", SIGKILL, "fluid_service (fluid_service 0.1.0"},
                    Fault{"dem", SIGSTOP, "no answer from dem_service"}),
    [](const testing::TestParamInfo<Fault>& i) {
      return std::string(i.param.service) + (i.param.signal == SIGKILL ? "_dies" : "_hangs");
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

int free_tcp_port() {
  zmq::socket_t s(plumbing::context(), zmq::socket_type::router);
  s.bind("tcp://127.0.0.1:*");
  const std::string ep = s.get(zmq::sockopt::last_endpoint);
  return std::atoi(ep.substr(ep.rfind(':') + 1).c_str());
}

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
