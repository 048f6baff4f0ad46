#pragma once
// The ZeroMQ transport of the protocol (docs/PROTOCOL.md). The coupler binds a ROUTER
// socket; each service connects a DEALER whose routing id is its role ("dem", "fluid").
// One protobuf Envelope per message. Every receive takes a deadline and returns a typed
// outcome: a message, a timeout, a lost peer (its connection closed: the process died, or
// ZeroMQ heartbeats gave up on a vanished or stopped peer), an invalid message (undecodable,
// wrong protocol version, out-of-sequence) or a refused connection (CURVE, curve.hpp). The
// same classes run over inproc:// endpoints in unit tests.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "cgcosim.pb.h"
#include "core/vec3.hpp"
#include "plumbing/curve.hpp"
#include "plumbing/heap.hpp"
#include "plumbing/wire_size.hpp"

namespace zmq {
class context_t;
class socket_t;
}  // namespace zmq

namespace cgc::plumbing {

using Envelope = cgcosim::wire::Envelope;
using Millis = std::chrono::milliseconds;

/// A packed double field of an envelope's body, written into the ZeroMQ frame straight
/// from its owner's memory when the envelope is sent: one copy fewer than packing it into
/// the envelope first (plumbing::put), for the large arrays of every coupling step. The
/// envelope leaves the field empty; the bytes on the wire parse to the same message. The
/// memory must stay valid until send() returns.
struct ArrayField {
  /// Takes the next block of the array's doubles.
  using Sink = std::function<void(std::span<const double>)>;
  /// Hands the whole array, in order, to `sink` in blocks of its choosing.
  using Source = std::function<void(const Sink& sink)>;
  ArrayField(int field_number, std::span<const double> values)
      : field(field_number), data(values.data()), count(values.size()) {}
  ArrayField(int field_number, std::span<const Vec3> values)
      : field(field_number), data(values.data()), count(3 * values.size()) {}
  /// `doubles` doubles handed over by `give` while the frame is encoded, for an array its
  /// owner holds in another order (the DEM's particles by id): no copy of the whole array.
  /// `give` must hand over exactly that many, and what it reads must stay valid until
  /// send() returns.
  ArrayField(int field_number, std::size_t doubles, Source give)
      : field(field_number), data(nullptr), count(doubles), source(std::move(give)) {}
  int field;         ///< field number in the body message (e.g. State::kPositionFieldNumber)
  const void* data;  ///< `count` doubles (null: `source` gives them)
  std::size_t count;
  Source source;
};

/// The protocol version this build speaks.
constexpr std::uint32_t kProtocolVersion = cgcosim::wire::PROTOCOL_VERSION_CURRENT;


/// What a receive produced.
struct Incoming {
  /// kRefused: a connection that failed CURVE authentication (the coupler's side: a client
  /// with an unknown key or none; a service's side: the coupler refused its key).
  enum class Kind { kMessage, kTimeout, kPeerLost, kInvalid, kRefused };
  Kind kind = Kind::kTimeout;
  std::string peer;      ///< routing id of the sender (coupler side) or "coupler"
  std::string address;   ///< the sender's IP address over tcp, "" over ipc (coupler side)
  Envelope envelope;     ///< valid when kind == kMessage
  std::string detail;    ///< why, for kPeerLost, kInvalid and kRefused
};


/// The process-wide ZeroMQ context (inproc:// endpoints need a shared one).
zmq::context_t& context();

/// Transport options shared by both ends.
struct LinkOptions {
  /// ZMTP heartbeats, answered by ZeroMQ's I/O thread even while the process computes: a
  /// peer that is gone, stopped (SIGSTOP) or cut off is dropped within interval + timeout.
  Millis heartbeat_interval{500};
  Millis heartbeat_timeout{2500};  ///< a peer silent this long is dropped (also the TTL)
  CurveKeys curve;                 ///< empty: plaintext (loopback tcp, ipc, inproc only)
  /// ZMQ_MAXMSGSIZE: ZeroMQ drops the connection of a peer whose next frame announces more
  /// bytes, before taking any of it into memory (reported as a lost peer).
  std::int64_t max_message_bytes = kWireLimitBytes;
  /// The heartbeat timeout the link runs with: heartbeat_timeout, plus, for a limit below
  /// the wire's (a scene's largest message, --max-message), the time its bytes beyond the
  /// first 64 MiB take at 50 MB/s (ipc here passed about 180 MB/s, gigabit Ethernet carries
  /// 117: the rest is margin for a loaded host). A heartbeat's answer waits behind a message in transit,
  /// so a link carrying a message that takes longer than the timeout to pass was dropped:
  /// the 880 MB DemSetup of 10^7 grains (about 5 s over ipc here). Scenes whose messages
  /// stay within 64 MiB (600,000 grains) keep 2.5 s; 10^7 grains get 21 s.
  Millis effective_heartbeat_timeout() const;
  /// Within how long a lost peer (gone, stopped, cut off) is dropped: heartbeat_interval +
  /// effective_heartbeat_timeout() (the next ping, then its unanswered timeout).
  Millis loss_bound() const { return heartbeat_interval + effective_heartbeat_timeout(); }
};

/// Counts the bytes and time spent moving messages (for summary.json).
struct TrafficStats {
  std::uint64_t messages_sent = 0, messages_received = 0;
  std::uint64_t bytes_sent = 0, bytes_received = 0;
  double encode_seconds = 0.0;  ///< serialising envelopes and handing them to ZeroMQ
  double decode_seconds = 0.0;  ///< parsing received envelopes
};

/// The coupler's end: binds and talks to any number of named peers.
class CouplerSocket {
 public:
  explicit CouplerSocket(const std::string& endpoint, const LinkOptions& options = {});
  ~CouplerSocket();
  CouplerSocket(const CouplerSocket&) = delete;
  CouplerSocket& operator=(const CouplerSocket&) = delete;

  /// The bound endpoint (for tcp://host:0, with the port the system chose).
  const std::string& endpoint() const { return endpoint_; }
  /// True when clients must authenticate with CURVE.
  bool secure() const { return zap_ != nullptr; }

  /// Sends to `peer`, stamping protocol version and this link's next sequence number,
  /// with `arrays` written into the envelope's body. Returns false when the peer is not
  /// (or no longer) connected.
  bool send(const std::string& peer, Envelope& envelope, std::span<const ArrayField> arrays = {});

  /// Waits up to `deadline` for a message from any peer, or for a known peer to drop.
  Incoming receive(Millis deadline);

  /// Forgets a peer's sequence state (after an Error, before it reconnects).
  void forget(const std::string& peer);

  const TrafficStats& stats() const { return stats_; }

 private:
  std::unique_ptr<ZapHandler> zap_;  ///< before the socket: it must outlive it
  std::unique_ptr<zmq::socket_t> socket_, monitor_;
  std::string endpoint_;
  std::map<std::string, std::uint64_t> sent_, received_;  ///< last sequence per peer
  std::map<int, std::string> peer_of_fd_;                  ///< to name a dropped connection
  std::int64_t max_message_bytes_;
  TrafficStats stats_;
};

/// A service's end: connects to the coupler under its role name.
class ServiceSocket {
 public:
  ServiceSocket(const std::string& endpoint, const std::string& role,
                const LinkOptions& options = {});
  ~ServiceSocket();
  ServiceSocket(const ServiceSocket&) = delete;
  ServiceSocket& operator=(const ServiceSocket&) = delete;

  /// Sends to the coupler, stamping version and sequence number, with `arrays` written
  /// into the envelope's body.
  void send(Envelope& envelope, std::span<const ArrayField> arrays = {});

  /// Waits up to `deadline` for the coupler's next message, or for its connection to drop.
  Incoming receive(Millis deadline);

  /// Sends `bytes` as they are, as one frame: no envelope (the fault tests send garbage).
  void send_raw(const std::string& bytes);

  const TrafficStats& stats() const { return stats_; }

 private:
  std::unique_ptr<zmq::socket_t> socket_, monitor_;
  std::uint64_t sent_ = 0, received_ = 0;
  bool connected_once_ = false;
  std::int64_t max_message_bytes_;
  TrafficStats stats_;
};

/// Human name of an envelope's body ("State", "Fields", ...), for messages and logs.
std::string body_name(const Envelope& envelope);
/// The same for a kind of body (Envelope::kState: "State").
std::string body_name(Envelope::BodyCase body);

}  // namespace cgc::plumbing
