// Hostile input over real sockets: a frame announcing 600 MB, processes that are no
// service of the run, and a coupler that sends a service nonsense. Each is refused with
// an Error or dropped with a log line, and nothing crashes: the coupler's run goes on when
// the intruder is not one of its services; a service stops with exit 1 and an Error that
// names what was wrong.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <functional>
#include <limits>
#include <thread>
#include <zmq.hpp>

#include "plumbing/arrays.hpp"
#include "plumbing/transport.hpp"
#include "process.hpp"

namespace cgc::test {
namespace {

namespace wire = cgcosim::wire;
using plumbing::Envelope;

int free_port() {
  zmq::socket_t s(plumbing::context(), zmq::socket_type::router);
  s.bind("tcp://127.0.0.1:*");
  const std::string ep = s.get(zmq::sockopt::last_endpoint);
  return std::atoi(ep.substr(ep.rfind(':') + 1).c_str());
}

/// Connects a plain TCP socket to 127.0.0.1:`port`, retrying for up to 20 s while the
/// coupler starts; -1 if it never listens.
int tcp_connect(int port) {
  for (int i = 0; i < 200; ++i) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return fd;
    close(fd);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return -1;
}

/// Writes what ZeroMQ's ZMTP 3.0 peer would (RFC 23): the greeting, a READY naming a
/// DEALER with routing id "dem", then the head of one message frame announcing `bytes`,
/// and only 1 kB of it.
void send_oversized_frame(int fd, std::uint64_t bytes) {
  std::string out(64, '\0');
  out[0] = '\xff';
  out[9] = '\x7f';
  out[10] = 3;  // version 3.0
  std::memcpy(&out[12], "NULL", 4);
  std::string ready = std::string("\x05READY", 6);
  auto property = [&](const std::string& name, const std::string& value) {
    ready += static_cast<char>(name.size()) + name;
    const std::uint32_t n = htonl(static_cast<std::uint32_t>(value.size()));
    ready.append(reinterpret_cast<const char*>(&n), 4);
    ready += value;
  };
  property("Socket-Type", "DEALER");
  property("Identity", "dem");
  out += '\x04';  // a short command frame
  out += static_cast<char>(ready.size());
  out += ready;
  out += '\x02';  // a long message frame: 8 bytes of size, big-endian
  for (int b = 7; b >= 0; --b) out += static_cast<char>((bytes >> (8 * b)) & 0xff);
  out += std::string(1024, 'x');
  ASSERT_EQ(write(fd, out.data(), out.size()), static_cast<ssize_t>(out.size()));
}

/// Reads until the peer closes the connection, up to `seconds`; true when it closed.
bool closed_by_peer(int fd, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  char buf[4096];
  while (std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) return true;  // EOF or reset
  }
  return false;
}

// A frame announcing 600 MB to the coupler, from a process calling itself "dem" before the
// real DEM has connected: ZeroMQ closes that connection after the frame's 9-byte head
// (ZMQ_MAXMSGSIZE of the falling particle's largest message: a part of a checkpoint image, 4 MiB, and 1 MiB), takes
// none of it into memory, and the run then starts with the real services and ends "ok".
TEST(HostileInput, FrameOf600MBIsRefusedBeforeItIsReadAndTheRunGoesOn) {
  const std::string dir = fresh_dir("oversized");
  const std::string ep = "tcp://127.0.0.1:" + std::to_string(free_port());
  Finished coupler;
  std::thread t([&] {
    coupler = run_command(coupler_exe() + " " + scene_path("falling_particle.yaml") + " --out " + dir +
                              " --endpoint " + ep + " --set run.duration=0.05 --set run.connect_timeout=60",
                          120);
  });
  const int fd = tcp_connect(std::atoi(ep.substr(ep.rfind(':') + 1).c_str()));
  ASSERT_GE(fd, 0);
  send_oversized_frame(fd, 600'000'000);
  // Without the limit ZeroMQ would allocate the 600 MB and wait for them; with it, it
  // hangs up at once (5 s: a loaded machine, not a deadline of the code).
  EXPECT_TRUE(closed_by_peer(fd, 5.0)) << "the coupler kept a connection announcing 600 MB";
  close(fd);
  const std::string bin = CGC_BINARY_DIR;
  const Finished services = run_command("sh -c '" + bin + "/dem_service/dem_service --connect " + ep + " & " + bin +
                                            "/fluid_service/fluid_service --connect " + ep + " & wait'",
                                        120);
  t.join();
  EXPECT_EQ(coupler.status, 0) << coupler.output << services.output;
  EXPECT_NE(read_file(dir + "/summary.json").find("\"status\": \"ok\""), std::string::npos) << coupler.output;
}

// Processes that are no service of the run, connecting while it runs: one calling itself
// "intruder" says Hello, sends garbage and a State; one with ZeroMQ's own (binary) routing
// id sends garbage; one calling itself "fluid" in a DEM-only run sends a Fields. Each is
// logged and dropped; the run ends "ok" with the scene's own results.
TEST(HostileInput, ProcessesThatAreNoServiceOfTheRunAreLoggedAndDropped) {
  const std::string dir = fresh_dir("intruders");
  BackgroundRun run(scene_path("falling_particle.yaml") + " --out " + dir +
                        " --set run.duration=2 --set fluid.model=none --set fluid.cells=[1,1,1]"
                        // Without gas a grain may fall the whole 25 m box: at 1e4 N/m that impact is
                        // refused (an overlap of 0.29 d, guards.hpp); 1e5 N/m gives 0.09 d. The run is only a vehicle.
                        " --set dem.stiffness=1e5",
                    dir + "/run.out");
  ASSERT_TRUE(wait_for_text(dir + "/coupler.log", "coupling steps", 60)) << read_file(dir + "/run.out");
  const std::string endpoint = "ipc://" + dir + "/coupler.sock";
  auto raw = [&](const char* id) {
    zmq::socket_t s(plumbing::context(), zmq::socket_type::dealer);
    if (id != nullptr) s.set(zmq::sockopt::routing_id, id);
    s.set(zmq::sockopt::linger, 2000);
    s.connect(endpoint);
    return s;
  };
  auto encoded = [](Envelope e, std::uint64_t sequence = 1) {
    e.set_protocol_version(plumbing::kProtocolVersion);
    e.set_sequence(sequence);
    return e.SerializeAsString();
  };
  Envelope hello, state, fields;
  hello.mutable_hello()->set_role(wire::ROLE_DEM);
  plumbing::put(std::vector<double>(6, 1.0), state.mutable_state()->mutable_position());
  plumbing::put(std::vector<double>(3, 1.0), fields.mutable_fields()->mutable_velocity());
  zmq::socket_t intruder = raw("intruder"), anonymous = raw(nullptr), fluid = raw("fluid");
  intruder.send(zmq::buffer(encoded(hello)));
  intruder.send(zmq::buffer(std::string("\xff\xfe garbage")));
  intruder.send(zmq::buffer(encoded(state, 2)));
  anonymous.send(zmq::buffer(std::string("\x0a\xff\xff\xff\xff truncated")));
  fluid.send(zmq::buffer(encoded(fields)));
  ASSERT_EQ(run.wait(120.0), 0) << read_file(dir + "/run.out");
  const std::string log = read_file(dir + "/coupler.log");
  EXPECT_NE(log.find("dropped Hello from a process calling itself 'intruder'"), std::string::npos) << log;
  EXPECT_NE(log.find("dropped State from a process calling itself 'intruder'"), std::string::npos) << log;
  EXPECT_NE(log.find("dropped Fields from a process calling itself 'fluid'"), std::string::npos) << log;
  EXPECT_NE(log.find("undecodable message"), std::string::npos) << log;
  EXPECT_NE(read_file(dir + "/summary.json").find("\"status\": \"ok\""), std::string::npos);
  EXPECT_NEAR(json_number(read_file(dir + "/summary.json"), "sim_seconds"), 2.0, 1e-9);
}

// ------------------------------------------------ the coupler against a broken service

struct BrokenService {
  const char* what;
  /// What the "dem" sends after its Hello (sequence 1) and the coupler's Setup.
  std::function<std::vector<std::string>()> frames;
  const char* message;  ///< the coupler's output must hold it
};

/// A DemStep that fits the falling particle's coupling interval of 1 ms.
Envelope state_answer(std::vector<double> position) {
  Envelope e;
  wire::State* s = e.mutable_state();
  plumbing::put(position, s->mutable_position());
  plumbing::put(std::vector<double>(6, 0.0), s->mutable_velocity());
  plumbing::put(std::vector<double>{0.001, 0.003}, s->mutable_radius());
  s->mutable_step()->set_time_step(1e-4);
  s->mutable_step()->set_ticks_per_step(10);
  s->mutable_step()->set_contact_time(2e-3);
  s->mutable_step()->set_stable_time_step(4e-4);
  return e;
}

/// Stamps `es` with version and sequence numbers from `first` on.
std::vector<std::string> stamped_from(std::uint64_t first, std::vector<Envelope> es) {
  std::vector<std::string> out;
  for (Envelope& e : es) {
    e.set_protocol_version(plumbing::kProtocolVersion);
    e.set_sequence(first++);
    out.push_back(e.SerializeAsString());
  }
  return out;
}

/// A DEM of the test's own at `endpoint`: connected, its Hello (as `program`) sent.
zmq::socket_t fake_dem(const std::string& endpoint, const char* program) {
  zmq::socket_t dem(plumbing::context(), zmq::socket_type::dealer);
  dem.set(zmq::sockopt::routing_id, "dem");
  dem.set(zmq::sockopt::linger, 2000);
  dem.set(zmq::sockopt::rcvtimeo, 20000);
  dem.connect(endpoint);
  Envelope hello;
  hello.mutable_hello()->set_role(wire::ROLE_DEM);
  hello.mutable_hello()->set_program(program);
  hello.mutable_hello()->add_capabilities("contact:linear_spring_dashpot");
  dem.send(zmq::buffer(stamped_from(1, {hello})[0]));
  return dem;
}

/// True when the coupler's Setup reached `dem` within its receive timeout.
bool dem_took_setup(zmq::socket_t& dem) {
  zmq::message_t setup;
  return dem.recv(setup).has_value();
}


class CouplerAgainstBrokenService : public testing::TestWithParam<BrokenService> {};

// The real coupler (a DEM-only falling particle) and a "dem" of the test's that says a
// proper Hello, takes the Setup and then answers the case's frames: the run stops with
// exit 1 naming the service and what was wrong, and summary.json says "failed".
TEST_P(CouplerAgainstBrokenService, StopsTheRunNamingWhatWasWrong) {
  const BrokenService& b = GetParam();
  const std::string dir = fresh_dir(std::string("broken_") + b.what);
  const std::string endpoint = "ipc://" + dir + "/c.sock";
  Finished coupler;
  std::thread t([&] {
    coupler = run_command(coupler_exe() + " " + scene_path("falling_particle.yaml") + " --out " + dir +
                              " --endpoint " + endpoint +
                              " --set fluid.model=none --set run.connect_timeout=20 --set run.step_timeout=10",
                          60);
  });
  zmq::socket_t dem = fake_dem(endpoint, "broken_dem");
  const bool got = dem_took_setup(dem);
  if (got)
    for (const std::string& f : b.frames()) dem.send(zmq::buffer(f));
  t.join();
  ASSERT_TRUE(got) << coupler.output;
  EXPECT_EQ(coupler.status, 1) << coupler.output;
  EXPECT_NE(coupler.output.find(b.message), std::string::npos) << coupler.output;
  EXPECT_NE(read_file(dir + "/summary.json").find("\"status\": \"failed\""), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Coupler, CouplerAgainstBrokenService,
    testing::Values(
        BrokenService{"garbage", [] { return std::vector<std::string>{"\x0a\xff\xff garbage"}; },
                      "invalid message from dem_service (broken_dem"},
        BrokenService{"wrong_version",
                      [] {
                        Envelope e = state_answer(std::vector<double>(6, 0.05));
                        e.set_protocol_version(plumbing::kProtocolVersion + 1);
                        e.set_sequence(2);
                        return std::vector<std::string>{e.SerializeAsString()};
                      },
                      "protocol version"},
        BrokenService{"sequence_gap", [] { return stamped_from(3, {state_answer(std::vector<double>(6, 0.05))}); },
                      "sequence number 3 in State, expected 2"},
        BrokenService{"wrong_body",
                      [] {
                        Envelope f;
                        f.mutable_fields();
                        return stamped_from(2, {f});
                      },
                      "unexpected Fields at tick 0 from dem_service (broken_dem"},
        BrokenService{"wrong_size", [] { return stamped_from(2, {state_answer(std::vector<double>(9, 0.05))}); },
                      "State.position from dem_service (broken_dem"},
        BrokenService{"non_finite",
                      [] {
                        return stamped_from(2, {state_answer({0.05, 0.05, 0.05, 0.05, std::nan(""), 0.05})});
                      },
                      "holds a non-finite value at index 4"},
        BrokenService{"oversized",
                      [] {
                        Envelope e = state_answer(std::vector<double>(6, 0.05));
                        plumbing::put(std::vector<double>(1000000, 0.05), e.mutable_state()->mutable_angular_velocity());
                        return stamped_from(2, {e});
                      },
                      "over the limit of 5242880 bytes"}),
    [](const testing::TestParamInfo<BrokenService>& i) { return std::string(i.param.what); });

// A connected DEM that answers its Setup, and with the answer sends six more States nobody
// asked for: the coupler, awaiting the gas's answer to its Setup (100,000 cells of model
// mac: tens of milliseconds to build), reads the six queued ones first and stops the run after
// the fourth instead of queueing them without end.
TEST(HostileInput, AServiceFloodingUnawaitedAnswersStopsTheRun) {
  const std::string dir = fresh_dir("flood");
  const std::string endpoint = "ipc://" + dir + "/c.sock";
  Finished coupler, fluid;
  std::thread t([&] {
    coupler = run_command(coupler_exe() + " " + scene_path("falling_particle.yaml") + " --out " + dir +
                              " --endpoint " + endpoint +
                              " --set run.connect_timeout=20 --set run.step_timeout=10 --set fluid.model=mac"
                              " --set fluid.cells=[20,250,20]",  // its Setup takes the gas tens of ms
                          60);
  });
  std::thread f([&] {
    fluid = run_command(std::string(CGC_BINARY_DIR) + "/fluid_service/fluid_service --connect " + endpoint, 60);
  });
  zmq::socket_t dem = fake_dem(endpoint, "flooding_dem");
  const bool got = dem_took_setup(dem);
  if (got) {
    const std::vector<Envelope> out(7, state_answer({0.025, 24.5, 0.05, 0.075, 24.5, 0.05}));  // the answer, six more
    for (const std::string& b : stamped_from(2, out)) dem.send(zmq::buffer(b));
  }
  t.join();
  f.join();
  ASSERT_TRUE(got) << coupler.output;
  EXPECT_EQ(coupler.status, 1) << coupler.output;
  EXPECT_NE(coupler.output.find("dem_service (flooding_dem, pid 0 on ) sent more than 4 answers that were not awaited"),
            std::string::npos)
      << coupler.output;
}

// ------------------------------------------------ a service against a hostile coupler

/// A valid Setup of one 2 mm particle for dem_service, or of a 1-cell uniform gas for
/// fluid_service.
Envelope valid_setup(const std::string& role) {
  Envelope e;
  wire::Setup* s = e.mutable_setup();
  s->set_receive_timeout_seconds(20.0);
  auto box = [](wire::Vec3* lo, wire::Vec3* hi) {
    plumbing::to_wire({0.0, 0.0, 0.0}, lo);
    plumbing::to_wire({0.1, 0.1, 0.1}, hi);
  };
  if (role == "dem") {
    wire::DemSetup* d = s->mutable_dem();
    d->set_contact_law("linear_spring_dashpot");
    d->mutable_contact()->set_k_n(1e4);
    d->mutable_contact()->set_restitution(0.5);
    d->mutable_contact()->set_friction(0.1);
    d->mutable_contact()->set_k_t_ratio(2.0 / 7.0);
    d->mutable_contact()->set_damping_t_ratio(2.0 / 7.0);
    box(d->mutable_box_lo(), d->mutable_box_hi());
    for (int f = 0; f < 6; ++f) d->add_walls(true);
    plumbing::put(std::vector<double>{0.05, 0.05, 0.05}, d->mutable_position());
    plumbing::put(std::vector<double>(3, 0.0), d->mutable_velocity());
    plumbing::put(std::vector<double>(3, 0.0), d->mutable_angular_velocity());
    plumbing::put(std::vector<double>{0.001}, d->mutable_radius());
    plumbing::put(std::vector<double>{1000.0}, d->mutable_density());
    d->set_coupling_interval(1e-3);
    d->set_time_step_fraction(0.05);
    d->set_threads(1);
  } else {
    wire::FluidSetup* f = s->mutable_fluid();
    f->set_model("uniform");
    f->set_nx(1);
    f->set_ny(1);
    f->set_nz(1);
    box(f->mutable_box_lo(), f->mutable_box_hi());
    f->set_gas_density(1.2);
    f->set_gas_viscosity(1.8e-5);
    f->set_tick_seconds(1e-4);
    f->set_ticks_per_step(10);
    f->set_threads(1);
    f->mutable_uniform();
  }
  return e;
}

struct Hostile {
  const char* what;
  const char* role;                              ///< "dem" or "fluid"
  std::function<std::vector<std::string>()> frames;  ///< what the coupler sends after Hello
  const char* message;                           ///< the Error's text (and the log's) must hold it
};

/// Stamps version and sequence numbers 1, 2, ... as the coupler's socket does.
std::vector<std::string> stamped(std::vector<Envelope> es) {
  std::vector<std::string> out;
  std::uint64_t n = 0;
  for (Envelope& e : es) {
    e.set_protocol_version(plumbing::kProtocolVersion);
    e.set_sequence(++n);
    out.push_back(e.SerializeAsString());
  }
  return out;
}

Envelope advance_message(std::int64_t from, std::int64_t until) {
  Envelope e;
  e.set_sim_tick(from);
  e.mutable_advance()->set_until_tick(until);
  return e;
}

class ServiceAgainstHostileCoupler : public testing::TestWithParam<Hostile> {};

// The test binds the coupler's ROUTER itself, starts the real service, takes its Hello and
// sends the case's frames. The service answers with an Error naming the problem and exits
// 1 (2 where the Error names a scene key), without a crash or a hang.
TEST_P(ServiceAgainstHostileCoupler, RefusesWithAnErrorAndStops) {
  const Hostile& h = GetParam();
  const std::string dir = fresh_dir(std::string("hostile_") + h.what);
  const std::string endpoint = "ipc://" + dir + "/c.sock";
  zmq::socket_t router(plumbing::context(), zmq::socket_type::router);
  router.set(zmq::sockopt::linger, 0);
  router.set(zmq::sockopt::rcvtimeo, 30000);
  router.bind(endpoint);
  Finished service;
  std::thread t([&] {
    service = run_command(std::string(CGC_BINARY_DIR) + "/" + h.role + "_service/" + h.role + "_service --connect " +
                              endpoint + " --max-message 1048576 --timeout 30",
                          60);
  });
  zmq::message_t id, body;
  ASSERT_TRUE(router.recv(id).has_value());
  ASSERT_TRUE(router.recv(body).has_value());
  Envelope hello;
  ASSERT_TRUE(hello.ParseFromArray(body.data(), static_cast<int>(body.size())));
  ASSERT_TRUE(hello.has_hello());
  std::string error;
  router.set(zmq::sockopt::rcvtimeo, 5000);
  for (const std::string& f : h.frames()) {
    router.send(zmq::buffer(id.to_string()), zmq::send_flags::sndmore);
    router.send(zmq::buffer(f), zmq::send_flags::none);
  }
  // Its answers (a State or Fields to a valid Setup), until the Error.
  for (int i = 0; i < 8 && error.empty(); ++i) {
    zmq::message_t from, reply;
    if (!router.recv(from).has_value() || !router.recv(reply).has_value()) break;
    Envelope e;
    if (e.ParseFromArray(reply.data(), static_cast<int>(reply.size())) && e.has_error()) error = e.error().message();
  }
  t.join();
  EXPECT_EQ(service.status, 1) << service.output;
  EXPECT_NE(service.output.find(h.message), std::string::npos) << service.output;
  if (std::string(h.what) != "oversized") {  // the link is gone: no Error can reach the coupler
    EXPECT_NE(error.find(h.message), std::string::npos) << "Error: " << error;
  }
}

std::vector<std::string> with(const std::string& role, const std::function<void(Envelope&)>& edit) {
  Envelope s = valid_setup(role);
  edit(s);
  return stamped({s});
}

INSTANTIATE_TEST_SUITE_P(
    Services, ServiceAgainstHostileCoupler,
    testing::Values(
        Hostile{"truncated", "dem",
                [] {
                  std::string s = stamped({valid_setup("dem")})[0];
                  return std::vector<std::string>{s.substr(0, s.size() / 2)};
                },
                "undecodable message"},
        Hostile{"wrong_version", "fluid",
                [] {
                  Envelope e = valid_setup("fluid");
                  e.set_protocol_version(plumbing::kProtocolVersion + 7);
                  e.set_sequence(1);
                  return std::vector<std::string>{e.SerializeAsString()};
                },
                "protocol version"},
        Hostile{"out_of_sequence", "fluid",
                [] {
                  std::vector<std::string> f = stamped({valid_setup("fluid"), advance_message(0, 10)});
                  return std::vector<std::string>{f[1]};  // sequence 2 first
                },
                "expected 1"},
        Hostile{"advance_before_setup", "dem", [] { return stamped({advance_message(0, 10)}); }, "Advance before Setup"},
        Hostile{"second_setup", "fluid", [] { return stamped({valid_setup("fluid"), valid_setup("fluid")}); },
                "a second Setup arrived"},
        Hostile{"wrong_role", "fluid", [] { return stamped({valid_setup("dem")}); }, "carries no FluidSetup"},
        Hostile{"advance_backwards", "fluid", [] { return stamped({valid_setup("fluid"), advance_message(0, -5)}); },
                "Advance from tick 0 to -5"},
        Hostile{"zero_ticks_per_step", "fluid",
                [] { return with("fluid", [](Envelope& e) { e.mutable_setup()->mutable_fluid()->set_ticks_per_step(0); }); },
                "FluidSetup.ticks_per_step must be >= 1"},
        Hostile{"infinite_tick", "fluid",
                [] {
                  return with("fluid", [](Envelope& e) {
                    e.mutable_setup()->mutable_fluid()->set_tick_seconds(std::numeric_limits<double>::infinity());
                  });
                },
                "FluidSetup.tick_seconds must be a finite number > 0"},
        Hostile{"huge_grid", "fluid",
                [] {
                  return with("fluid", [](Envelope& e) {
                    wire::FluidSetup* f = e.mutable_setup()->mutable_fluid();
                    f->set_nx(100000);
                    f->set_ny(100000);
                    f->set_nz(100000);
                  });
                },
                "its Fields would not fit a message"},
        Hostile{"negative_radius", "dem",
                [] { return with("dem", [](Envelope& e) { e.mutable_setup()->mutable_dem()->set_radius(0, -0.001); }); },
                "DemSetup.radius[0] = -0.001"},
        Hostile{"nan_position", "dem",
                [] {
                  return with("dem", [](Envelope& e) { e.mutable_setup()->mutable_dem()->set_position(1, std::nan("")); });
                },
                "DemSetup.position holds a non-finite value at index 1"},
        Hostile{"radius_count", "dem",
                [] {
                  return with("dem", [](Envelope& e) { e.mutable_setup()->mutable_dem()->add_position(0.0); });
                },
                "DemSetup.position has 4 values, expected 3"},
        Hostile{"inverted_box", "dem",
                [] {
                  return with("dem", [](Envelope& e) { e.mutable_setup()->mutable_dem()->mutable_box_hi()->set_y(-1.0); });
                },
                "DemSetup.box_hi must exceed box_lo"},
        Hostile{"forces_wrong_size", "dem",
                [] {
                  Envelope f;
                  plumbing::put(std::vector<double>(6, 0.0), f.mutable_forces()->mutable_force());
                  return stamped({valid_setup("dem"), f});
                },
                "Forces.force has 6 values, expected 3"},
        Hostile{"forces_non_finite", "dem",
                [] {
                  Envelope f;
                  plumbing::put(std::vector<double>{0.0, std::numeric_limits<double>::infinity(), 0.0},
                                f.mutable_forces()->mutable_force());
                  return stamped({valid_setup("dem"), f});
                },
                "non-finite value at index 1"},
        Hostile{"oversized", "fluid",
                [] {
                  Envelope x;
                  plumbing::put(std::vector<double>(200000, 1.0), x.mutable_exchange()->mutable_porosity());
                  return stamped({valid_setup("fluid"), x});
                },
                "over the limit of 1048576 bytes"}),
    [](const testing::TestParamInfo<Hostile>& i) { return std::string(i.param.what); });

}  // namespace
}  // namespace cgc::test
