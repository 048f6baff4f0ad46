// The transport over inproc:// (same classes as ipc:// and tcp://): envelopes round-trip,
// a wrong protocol version or a skipped sequence number is reported as invalid, deadlines
// expire, and a peer whose process closes its socket is reported as lost. Arrays from the
// wire are refused when their size is wrong or a value is not finite.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <limits>
#include <thread>
#include <zmq.hpp>

#include "core/error.hpp"
#include "plumbing/arrays.hpp"
#include "plumbing/transport.hpp"

namespace cgc::plumbing {
namespace {

namespace wire = cgcosim::wire;

std::string unique_endpoint(const char* kind) {
  static std::atomic<int> n{0};
  return std::string(kind) + "cgc-test-" + std::to_string(getpid()) + "-" + std::to_string(n++);
}

/// A bare DEALER named `id`: a peer that writes whatever bytes a test wants.
zmq::socket_t raw_peer(const CouplerSocket& coupler, const char* id) {
  zmq::socket_t raw(context(), zmq::socket_type::dealer);
  raw.set(zmq::sockopt::routing_id, id);
  raw.connect(coupler.endpoint());
  return raw;
}

TEST(Transport, EnvelopeRoundTripBothWays) {
  CouplerSocket coupler(unique_endpoint("inproc://"));
  ServiceSocket dem(coupler.endpoint(), "dem");

  Envelope hello;
  hello.mutable_hello()->set_role(cgcosim::wire::ROLE_DEM);
  hello.mutable_hello()->set_pid(1234);
  dem.send(hello);
  Incoming in = coupler.receive(Millis(2000));
  ASSERT_EQ(in.kind, Incoming::Kind::kMessage) << in.detail;
  EXPECT_EQ(in.peer, "dem");
  EXPECT_EQ(in.envelope.hello().pid(), 1234);
  EXPECT_EQ(in.envelope.sequence(), 1u);
  EXPECT_EQ(in.envelope.protocol_version(), kProtocolVersion);

  Envelope forces;
  forces.set_sim_tick(4300);
  const std::vector<Vec3> f = {{1.0, -2.0, 3.5e-9}, {0.0, 1e300, -0.0}};
  put(f, forces.mutable_forces()->mutable_force());
  ASSERT_TRUE(coupler.send("dem", forces));
  Incoming back = dem.receive(Millis(2000));
  ASSERT_EQ(back.kind, Incoming::Kind::kMessage) << back.detail;
  EXPECT_EQ(back.envelope.sim_tick(), 4300);
  const auto got = get_vec3(back.envelope.forces().force(), 2, "force");
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(got[i][k], f[i][k]);  // bit-exact
}

TEST(Transport, WrongProtocolVersionIsInvalidAndNamed) {
  CouplerSocket coupler(unique_endpoint("inproc://"));
  // A peer that stamps version 99, as one built from another .proto would.
  zmq::socket_t raw = raw_peer(coupler, "fluid");
  Envelope e;
  e.set_protocol_version(99);
  e.set_sequence(1);
  e.mutable_hello()->set_role(cgcosim::wire::ROLE_FLUID);
  raw.send(zmq::buffer(e.SerializeAsString()));
  Incoming in = coupler.receive(Millis(2000));
  ASSERT_EQ(in.kind, Incoming::Kind::kInvalid);
  EXPECT_EQ(in.peer, "fluid");
  EXPECT_NE(in.detail.find("protocol version 99"), std::string::npos) << in.detail;
}

TEST(Transport, SkippedSequenceNumberIsInvalid) {
  CouplerSocket coupler(unique_endpoint("inproc://"));
  zmq::socket_t raw = raw_peer(coupler, "dem");
  Envelope e;
  e.set_protocol_version(kProtocolVersion);
  e.mutable_hello();
  e.set_sequence(1);
  raw.send(zmq::buffer(e.SerializeAsString()));
  e.set_sequence(3);  // 2 went missing
  raw.send(zmq::buffer(e.SerializeAsString()));
  EXPECT_EQ(coupler.receive(Millis(2000)).kind, Incoming::Kind::kMessage);
  Incoming in = coupler.receive(Millis(2000));
  ASSERT_EQ(in.kind, Incoming::Kind::kInvalid);
  EXPECT_NE(in.detail.find("expected 2"), std::string::npos) << in.detail;
}

TEST(Transport, GarbageIsInvalidNotACrash) {
  CouplerSocket coupler(unique_endpoint("inproc://"));
  zmq::socket_t raw = raw_peer(coupler, "dem");
  raw.send(zmq::buffer(std::string("\xff\xff\xff\xff garbage", 13)));
  EXPECT_EQ(coupler.receive(Millis(2000)).kind, Incoming::Kind::kInvalid);
}

// A text field of invalid UTF-8 makes the message undecodable, and protobuf's own line
// about it (one per message: a flood, from a hostile peer) does not reach stderr.
TEST(Transport, InvalidUtf8IsInvalidAndNotLoggedByProtobuf) {
  CouplerSocket coupler(unique_endpoint("inproc://"));
  zmq::socket_t raw = raw_peer(coupler, "dem");
  Envelope e;
  e.set_protocol_version(kProtocolVersion);
  e.set_sequence(1);
  e.mutable_hello()->set_program("\xff\xfe not UTF-8");
  std::string bytes;
  ASSERT_TRUE(e.SerializePartialToString(&bytes));
  testing::internal::CaptureStderr();
  raw.send(zmq::buffer(bytes));
  const Incoming in = coupler.receive(Millis(2000));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(in.kind, Incoming::Kind::kInvalid);
  EXPECT_NE(in.detail.find("undecodable"), std::string::npos) << in.detail;
  EXPECT_EQ(err, "");
}

TEST(Transport, ReceiveDeadlineExpires) {
  CouplerSocket coupler(unique_endpoint("inproc://"));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(coupler.receive(Millis(150)).kind, Incoming::Kind::kTimeout);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(waited, 0.14);  // it did wait; an upper bound would be a timing assertion
}

TEST(Transport, TheHeartbeatTimeoutCoversTheLargestMessageOfTheLink) {
  // A heartbeat's answer waits behind a message in transit: the 880 MB DemSetup of a
  // 9,969,414-grain scene (largest message 1,007,959,454 bytes) took about 5 s over ipc
  // here and the 2.5 s timeout dropped the link. The timeout grows by the bytes beyond
  // 64 MiB at 50 MB/s: (1,007,959,454 - 67,108,864) / 5e7 = 18.817 s, 18,818 ms rounded up.
  LinkOptions o;
  EXPECT_EQ(o.effective_heartbeat_timeout().count(), 2500);  // no limit told: as before
  o.max_message_bytes = std::int64_t{64} << 20;
  EXPECT_EQ(o.effective_heartbeat_timeout().count(), 2500);  // 600,000 grains: as before
  o.max_message_bytes = 1'007'959'454;
  EXPECT_EQ(o.effective_heartbeat_timeout().count(), 2500 + 18'818);
}

TEST(Transport, ClosedPeerIsReportedLostOverIpc) {
  // ipc:// (a real socket file), since inproc pipes do not report disconnects.
  const std::string path = "/tmp/" + unique_endpoint("") + ".sock";
  CouplerSocket coupler("ipc://" + path);
  {
    ServiceSocket dem(coupler.endpoint(), "dem");
    Envelope hello;
    hello.mutable_hello();
    dem.send(hello);
    ASSERT_EQ(coupler.receive(Millis(2000)).kind, Incoming::Kind::kMessage);
  }  // the service's socket closes, as when its process dies
  Incoming in = coupler.receive(Millis(5000));
  EXPECT_EQ(in.kind, Incoming::Kind::kPeerLost);
  EXPECT_EQ(in.peer, "dem");
  std::remove(path.c_str());
}

// Arrays written from the sender's memory (ArrayField), or handed over in blocks by a
// source as the frame is written, arrive as the same message as arrays packed into the
// envelope: the scalar fields of the body and of the envelope, and
// every value bit for bit, both directions, with an empty array among them.
TEST(Transport, ArraysSentFromTheirOwnMemoryArriveAsIfPacked) {
  CouplerSocket coupler(unique_endpoint("inproc://"));
  ServiceSocket dem(coupler.endpoint(), "dem");
  const std::vector<Vec3> x = {{0.01, 0.2, -0.0}, {1e-300, 3.0, 0.5}, {-7.25, 1e300, 2.0}};
  const std::vector<double> r = {0.003, 0.0025, 0.001}, none;

  Envelope packed;
  packed.set_sim_tick(77);
  wire::State* ps = packed.mutable_state();
  put(x, ps->mutable_position());
  put(x, ps->mutable_velocity());
  put(r, ps->mutable_radius());
  ps->set_kinetic_energy(1.5);
  ps->set_steps_done(123456789);
  ps->mutable_timing()->set_compute_seconds(0.25);
  dem.send(packed);
  const Incoming a = coupler.receive(Millis(2000));
  ASSERT_EQ(a.kind, Incoming::Kind::kMessage) << a.detail;

  Envelope bare;
  bare.set_sim_tick(77);
  wire::State* bs = bare.mutable_state();
  bs->set_kinetic_energy(1.5);
  bs->set_steps_done(123456789);
  bs->mutable_timing()->set_compute_seconds(0.25);
  // The velocities from a source, in blocks of 4 and 5 doubles (not whole vectors).
  const ArrayField arrays[] = {{wire::State::kPositionFieldNumber, x},
                               {wire::State::kVelocityFieldNumber, 9,
                                [&](const ArrayField::Sink& sink) {
                                  const std::span<const double> all(&x[0].x, 9);
                                  sink(all.first(4));
                                  sink(all.subspan(4));
                                }},
                               {wire::State::kRadiusFieldNumber, r}};
  dem.send(bare, arrays);
  const Incoming b = coupler.receive(Millis(2000));
  ASSERT_EQ(b.kind, Incoming::Kind::kMessage) << b.detail;
  EXPECT_EQ(b.envelope.sequence(), a.envelope.sequence() + 1);
  Envelope same = b.envelope;
  same.set_sequence(a.envelope.sequence());
  EXPECT_EQ(same.SerializeAsString(), a.envelope.SerializeAsString());  // every field, bit for bit

  Envelope forces;
  forces.mutable_forces();
  const ArrayField force[] = {{wire::Forces::kForceFieldNumber, x}, {wire::Forces::kBetaFieldNumber, none}};
  ASSERT_TRUE(coupler.send("dem", forces, force));
  const Incoming c = dem.receive(Millis(2000));
  ASSERT_EQ(c.kind, Incoming::Kind::kMessage) << c.detail;
  ASSERT_TRUE(c.envelope.has_forces());
  EXPECT_EQ(c.envelope.forces().beta_size(), 0);
  const auto got = get_vec3(c.envelope.forces().force(), 3, "force");
  EXPECT_EQ(std::memcmp(got.data(), x.data(), 3 * sizeof(Vec3)), 0);
}

TEST(Arrays, WrongSizeAndNonFiniteValuesAreRefused) {
  Doubles d;
  put(std::vector<double>{1.0, 2.0, 3.0}, &d);
  EXPECT_THROW(get_vec3(d, 2, "State.position"), RunError);
  EXPECT_NO_THROW(get_vec3(d, 1, "State.position"));
  d.Set(1, std::nan(""));
  try {
    get_scalars(d, 3, "Exchange.beta");
    FAIL();
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("Exchange.beta"), std::string::npos);
  }
}

TEST(Arrays, EveryKindOfNonFiniteValueIsFoundAnywhereInALongArray) {
  // Long enough for the vectorised pass and its remainder loop; the largest finite
  // double and the smallest subnormal must pass.
  std::vector<double> v(3 * 1001);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = (i % 2 ? -1.0 : 1.0) * 1e-3 * static_cast<double>(i);
  v[5] = std::numeric_limits<double>::max();
  v[6] = -std::numeric_limits<double>::denorm_min();
  Doubles d;
  put(v, &d);
  const std::vector<Vec3> back = get_vec3(d, 1001, "State.velocity");
  EXPECT_EQ(std::memcmp(back.data(), v.data(), v.size() * sizeof(double)), 0);
  const double bad[] = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                        std::nan(""), -std::nan("")};
  for (std::size_t at : {std::size_t{0}, std::size_t{17}, v.size() - 1}) {
    for (double b : bad) {
      Doubles e = d;
      e.Set(static_cast<int>(at), b);
      try {
        get_vec3(e, 1001, "State.velocity");
        ADD_FAILURE() << b << " at " << at << " passed";
      } catch (const RunError& err) {
        EXPECT_NE(std::string(err.what()).find("index " + std::to_string(at)), std::string::npos) << err.what();
      }
    }
  }
}

// ZMQ_MAXMSGSIZE: a frame over the limit never reaches the receiver, which sees the
// sender's connection closed and says what the limit was; one under it passes. Over
// ipc:// (inproc:// hands messages over without the wire decoder that enforces it).
TEST(Transport, MessageOverTheLimitIsRefusedAndTheLimitNamed) {
  const std::string path = "/tmp/" + unique_endpoint("") + ".sock";
  LinkOptions small;
  small.max_message_bytes = 1 << 20;
  CouplerSocket coupler("ipc://" + path, small);
  ServiceSocket dem(coupler.endpoint(), "dem");
  Envelope hello;
  hello.mutable_hello()->set_role(wire::ROLE_DEM);
  dem.send(hello);
  ASSERT_EQ(coupler.receive(Millis(2000)).kind, Incoming::Kind::kMessage);
  Envelope state;
  const std::vector<double> under((1 << 20) / 8 - 1000, 0.5), over((1 << 20) / 8 + 1, 0.5);
  put(under, state.mutable_state()->mutable_radius());
  dem.send(state);
  const Incoming ok = coupler.receive(Millis(2000));
  ASSERT_EQ(ok.kind, Incoming::Kind::kMessage) << ok.detail;
  EXPECT_EQ(ok.envelope.state().radius_size(), static_cast<int>(under.size()));
  put(over, state.mutable_state()->mutable_radius());
  dem.send(state);
  const Incoming in = coupler.receive(Millis(5000));
  ASSERT_EQ(in.kind, Incoming::Kind::kPeerLost) << in.detail;
  EXPECT_EQ(in.peer, "dem");
  EXPECT_NE(in.detail.find("over the limit of 1048576 bytes"), std::string::npos) << in.detail;
  std::remove(path.c_str());
}

TEST(Transport, ServiceRefusesAMessageOverItsLimit) {
  const std::string path = "/tmp/" + unique_endpoint("") + ".sock";
  CouplerSocket coupler("ipc://" + path);
  LinkOptions small;
  small.max_message_bytes = 64 << 10;
  ServiceSocket fluid(coupler.endpoint(), "fluid", small);
  Envelope hello;
  hello.mutable_hello()->set_role(wire::ROLE_FLUID);
  fluid.send(hello);
  ASSERT_EQ(coupler.receive(Millis(2000)).kind, Incoming::Kind::kMessage);
  Envelope exchange;
  put(std::vector<double>(10000, 1.0), exchange.mutable_exchange()->mutable_porosity());  // 80 kB
  ASSERT_TRUE(coupler.send("fluid", exchange));
  const Incoming in = fluid.receive(Millis(5000));
  ASSERT_EQ(in.kind, Incoming::Kind::kPeerLost) << in.detail;
  EXPECT_NE(in.detail.find("over the limit of 65536 bytes"), std::string::npos) << in.detail;
  std::remove(path.c_str());
}

// largest_message_bytes bounds the protocol's largest messages of a scene's sizes: a
// DemSetup of n particles with every array, a partial State with every id, a Fields of
// c cells; and it is not wasteful (within 2x of them, plus its fixed 1 MiB).
TEST(Transport, LargestMessageBoundsTheProtocolsLargestMessages) {
  const std::size_t n = 5000, c = 4000;
  Envelope setup;
  wire::DemSetup* d = setup.mutable_setup()->mutable_dem();
  const std::vector<double> v3(3 * n, 1.0 / 3.0), v1(n, 1.0 / 3.0), c3(3 * c, 1.0 / 3.0), c1(c, 1.0 / 3.0);
  put(v3, d->mutable_position());
  put(v3, d->mutable_velocity());
  put(v3, d->mutable_angular_velocity());
  put(v1, d->mutable_radius());
  put(v1, d->mutable_density());
  d->set_contact_law("linear_spring_dashpot");
  for (int f = 0; f < 6; ++f) d->add_walls(true);
  Envelope state;
  wire::State* st = state.mutable_state();
  put(v3, st->mutable_position());
  put(v3, st->mutable_velocity());
  put(v3, st->mutable_angular_velocity());
  put(v1, st->mutable_radius());
  for (std::uint32_t i = 0; i < n; ++i) st->add_changed(4'000'000'000u - i);  // 5-byte varints
  Envelope fields;
  put(c3, fields.mutable_fields()->mutable_velocity());
  put(c1, fields.mutable_fields()->mutable_pressure());
  put(c3, fields.mutable_fields()->mutable_pressure_gradient());
  for (Envelope* e : {&setup, &state, &fields}) {
    e->set_protocol_version(kProtocolVersion);
    e->set_sequence(~std::uint64_t{0});
    e->set_sim_tick(std::numeric_limits<std::int64_t>::max());
  }
  const std::uint64_t fixed = 1 << 20;
  // Not below a part of a checkpoint image (kImagePart) either: the bound is at most twice
  // the largest message or that part, and the 1 MiB around them.
  auto at_most = [&](const Envelope& e) { return std::max<std::uint64_t>(2 * e.ByteSizeLong(), kImagePart) + fixed; };
  for (const Envelope* e : {&setup, &state}) {
    EXPECT_LE(e->ByteSizeLong(), largest_message_bytes(n, 0)) << body_name(*e);
    EXPECT_GE(at_most(*e), largest_message_bytes(n, 0)) << body_name(*e);
  }
  EXPECT_LE(fields.ByteSizeLong(), largest_message_bytes(0, c));
  EXPECT_GE(at_most(fields), largest_message_bytes(0, c));
  Envelope part;  // a whole part of a checkpoint image, in its envelope
  part.set_protocol_version(kProtocolVersion);
  part.set_sequence(~std::uint64_t{0});
  part.set_sim_tick(std::numeric_limits<std::int64_t>::max());
  part.mutable_checkpoint_state()->set_format("dem_service 1");
  part.mutable_checkpoint_state()->set_state(std::string(kImagePart, 'x'));
  part.mutable_checkpoint_state()->set_part(~0u);
  part.mutable_checkpoint_state()->set_parts(~0u);
  EXPECT_LE(part.ByteSizeLong(), largest_message_bytes(1, 1));
  // Sizes whose bound would overflow saturate instead of wrapping to a small number.
  EXPECT_GT(largest_message_bytes(~std::uint64_t{0}, 0), static_cast<std::uint64_t>(kWireLimitBytes));
  EXPECT_GT(largest_message_bytes(0, ~std::uint64_t{0} / 8), static_cast<std::uint64_t>(kWireLimitBytes));
}

}  // namespace
}  // namespace cgc::plumbing

// CURVE (curve.hpp) over real tcp sockets on loopback: the coupler admits the services
// whose public keys it was given, under the role of their key, and refuses any other key,
// a client without keys and plaintext tcp off loopback.
namespace cgc::plumbing {
namespace {

struct Pair {
  std::string pub, secret;
};

Pair key_pair() {
  char pub[41], secret[41];
  EXPECT_EQ(zmq_curve_keypair(pub, secret), 0);
  return {pub, secret};
}

struct Keys {
  Pair coupler = key_pair(), dem = key_pair(), fluid = key_pair();
  LinkOptions coupler_side() const {
    LinkOptions o;
    o.curve.secret_key = coupler.secret;
    o.curve.public_key = coupler.pub;
    o.curve.clients = {{"dem", dem.pub}, {"fluid", fluid.pub}};
    return o;
  }
  LinkOptions service_side(const Pair& own) const {
    LinkOptions o;
    o.curve.secret_key = own.secret;
    o.curve.public_key = own.pub;
    o.curve.server_key = coupler.pub;
    return o;
  }
};

Incoming hello_from(CouplerSocket& coupler, ServiceSocket& service) {
  Envelope hello;
  hello.mutable_hello();
  service.send(hello);
  return coupler.receive(Millis(5000));
}

TEST(Curve, AdmitsTheKeysGivenAndTheirRoles) {
  ASSERT_TRUE(zmq_has("curve"));
  const Keys k;
  CouplerSocket coupler("tcp://127.0.0.1:*", k.coupler_side());
  EXPECT_TRUE(coupler.secure());
  ServiceSocket dem(coupler.endpoint(), "dem", k.service_side(k.dem));
  const Incoming in = hello_from(coupler, dem);
  ASSERT_EQ(in.kind, Incoming::Kind::kMessage) << in.detail;
  EXPECT_EQ(in.peer, "dem");
  EXPECT_EQ(in.address, "127.0.0.1");
  Envelope reply;
  reply.mutable_shutdown()->set_reason("encrypted both ways");
  ASSERT_TRUE(coupler.send("dem", reply));
  const Incoming back = dem.receive(Millis(5000));
  ASSERT_EQ(back.kind, Incoming::Kind::kMessage) << back.detail;
  EXPECT_EQ(back.envelope.shutdown().reason(), "encrypted both ways");
}

TEST(Curve, AKeyOfAnotherRoleIsInvalid) {
  const Keys k;
  CouplerSocket coupler("tcp://127.0.0.1:*", k.coupler_side());
  ServiceSocket impostor(coupler.endpoint(), "dem", k.service_side(k.fluid));  // fluid's key, dem's name
  const Incoming in = hello_from(coupler, impostor);
  ASSERT_EQ(in.kind, Incoming::Kind::kInvalid);
  EXPECT_NE(in.detail.find("key of 'fluid'"), std::string::npos) << in.detail;
}

TEST(Curve, AnUnknownKeyIsRefusedAndNamed) {
  const Keys k;
  CouplerSocket coupler("tcp://127.0.0.1:*", k.coupler_side());
  const Pair stranger = key_pair();
  ServiceSocket dem(coupler.endpoint(), "dem", k.service_side(stranger));
  const Incoming in = hello_from(coupler, dem);
  ASSERT_EQ(in.kind, Incoming::Kind::kRefused) << in.detail;
  EXPECT_NE(in.detail.find(stranger.pub), std::string::npos) << in.detail;
  EXPECT_NE(in.detail.find("127.0.0.1"), std::string::npos) << in.detail;
  // The service hears that its key was refused.
  EXPECT_EQ(dem.receive(Millis(5000)).kind, Incoming::Kind::kRefused);
}

TEST(Curve, AClientWithoutKeysIsRefused) {
  const Keys k;
  CouplerSocket coupler("tcp://127.0.0.1:*", k.coupler_side());
  ServiceSocket dem(coupler.endpoint(), "dem");
  const Incoming in = hello_from(coupler, dem);
  ASSERT_EQ(in.kind, Incoming::Kind::kRefused) << in.detail;
  EXPECT_NE(in.detail.find("without CURVE"), std::string::npos) << in.detail;
}

TEST(Curve, PlaintextTcpOffLoopbackIsRefusedOnBothEnds) {
  EXPECT_THROW(CouplerSocket("tcp://0.0.0.0:*"), InputError);
  EXPECT_THROW(CouplerSocket("tcp://*:*"), InputError);
  EXPECT_THROW(ServiceSocket("tcp://192.0.2.1:5555", "dem"), InputError);
  EXPECT_FALSE(is_network_endpoint("tcp://127.0.0.1:5555"));
  EXPECT_FALSE(is_network_endpoint("tcp://localhost:5555"));
  EXPECT_FALSE(is_network_endpoint("tcp://[::1]:5555"));
  EXPECT_FALSE(is_network_endpoint("ipc:///tmp/x.sock"));
  EXPECT_TRUE(is_network_endpoint("tcp://10.213.1.1:5555"));
  EXPECT_EQ(loopback_by_default("tcp://:5555"), "tcp://127.0.0.1:5555");
  // With keys, any address is allowed.
  const Keys k;
  EXPECT_NO_THROW(CouplerSocket("tcp://0.0.0.0:*", k.coupler_side()));
}

}  // namespace
}  // namespace cgc::plumbing
