#include "plumbing/transport.hpp"

#include <malloc.h>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <atomic>
#include <cerrno>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <zmq.hpp>

#include "core/error.hpp"

namespace cgc::plumbing {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Protobuf logs every string field of invalid UTF-8 it parses to stderr: a hostile peer
/// could fill the log with them. The parse fails all the same (the message is reported
/// "undecodable"), so only fatal messages are let through.
void quiet_protobuf_log() {
  static std::once_flag once;
  std::call_once(once, [] {
    google::protobuf::SetLogHandler([](google::protobuf::LogLevel level, const char* file, int line,
                                       const std::string& message) {
      if (level == google::protobuf::LOGLEVEL_FATAL) std::fprintf(stderr, "[libprotobuf %s:%d] %s\n", file, line, message.c_str());
    });
  });
}

void apply_options(zmq::socket_t& s, const LinkOptions& o) {
  // A last Error or Shutdown still goes out when the process closes right after sending.
  s.set(zmq::sockopt::linger, 1000);
  s.set(zmq::sockopt::heartbeat_ivl, static_cast<int>(o.heartbeat_interval.count()));
  const int timeout = static_cast<int>(o.effective_heartbeat_timeout().count());
  s.set(zmq::sockopt::heartbeat_timeout, timeout);
  s.set(zmq::sockopt::heartbeat_ttl, timeout);
  // Kernel buffers that hold a whole particle message: a 300k-particle State is 14 MB,
  // and with the default ~200 kB buffers every message costs hundreds of wake-ups.
  s.set(zmq::sockopt::sndbuf, 8 << 20);
  s.set(zmq::sockopt::rcvbuf, 8 << 20);
  s.set(zmq::sockopt::maxmsgsize, o.max_message_bytes);
  quiet_protobuf_log();
}

/// Why a connection closed, for a lost peer: ZeroMQ says no more than that it closed.
std::string closed_because(const std::string& what, std::int64_t max_message_bytes) {
  return what + ": its process ended, or it sent a message over the limit of " + std::to_string(max_message_bytes) +
         " bytes, which ZeroMQ refuses";
}

/// Attaches a monitor (PAIR over inproc) reporting connection events of `s`.
std::unique_ptr<zmq::socket_t> attach_monitor(zmq::socket_t& s, int events) {
  static std::atomic<int> counter{0};
  const std::string address = "inproc://cgc-monitor-" + std::to_string(counter++);
  if (zmq_socket_monitor(s.handle(), address.c_str(), events) != 0)
    throw RunError("cannot monitor socket: " + std::string(zmq_strerror(zmq_errno())));
  auto m = std::make_unique<zmq::socket_t>(context(), zmq::socket_type::pair);
  m->set(zmq::sockopt::linger, 0);
  m->connect(address);
  return m;
}

struct MonitorEvent {
  std::uint16_t event = 0;
  std::int32_t value = 0;  ///< the connection's file descriptor for (dis)connect events
};

MonitorEvent read_event(zmq::socket_t& monitor) {
  zmq::message_t head, address;
  MonitorEvent ev;
  if (!monitor.recv(head) || head.size() < 6) return ev;
  (void)monitor.recv(address);
  std::memcpy(&ev.event, head.data(), 2);
  std::memcpy(&ev.value, static_cast<const char*>(head.data()) + 2, 4);
  return ev;
}

/// Which of a socket and its monitor is readable first, by `end`.
enum class Ready { kSocket, kMonitor, kTimeout };

/// Runs `call`; a signal that interrupts it (EINTR: the coupler's SIGINT and SIGTERM, a
/// profiler's or libFuzzer's timer) is no error: false, and the wait goes on.
template <typename F>
bool uninterrupted(F&& call) {
  try {
    call();
    return true;
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) throw;
    return false;
  }
}

Ready wait_readable(zmq::socket_t& socket, zmq::socket_t& monitor, Clock::time_point end) {
  // A message already queued needs no poll (each poll is several system calls).
  int events = 0;
  if (uninterrupted([&] { events = socket.get(zmq::sockopt::events); }) && (events & ZMQ_POLLIN)) return Ready::kSocket;
  for (;;) {
    const auto left = std::chrono::duration_cast<Millis>(end - Clock::now());
    zmq::pollitem_t items[] = {{socket.handle(), 0, ZMQ_POLLIN, 0}, {monitor.handle(), 0, ZMQ_POLLIN, 0}};
    uninterrupted([&] { zmq::poll(items, 2, std::max(left, Millis(0))); });
    if (items[0].revents & ZMQ_POLLIN) return Ready::kSocket;  // messages before events
    if (items[1].revents & ZMQ_POLLIN) return Ready::kMonitor;
    if (Clock::now() >= end) return Ready::kTimeout;
  }
}

/// Serialises straight into the ZeroMQ frame (one copy), with `arrays` appended to the
/// body as packed fields. Protobuf parsers accept a message's fields in any order, so the
/// body is written as its serialised remainder followed by each array as tag, byte length
/// and the raw little-endian doubles (docs/PROTOCOL.md, wire format).
zmq::message_t encode(const Envelope& e, std::span<const ArrayField> arrays) {
  if (arrays.empty()) {
    zmq::message_t msg(e.ByteSizeLong());
    if (!e.SerializeToArray(msg.data(), static_cast<int>(msg.size())))
      throw RunError("cannot encode " + body_name(e));
    return msg;
  }
  static_assert(std::endian::native == std::endian::little, "the wire's doubles are little-endian");
  namespace pb = google::protobuf;
  using pb::io::CodedOutputStream;
  const pb::FieldDescriptor* body_field = Envelope::descriptor()->FindFieldByNumber(static_cast<int>(e.body_case()));
  CGC_ASSERT(body_field != nullptr, "arrays need an envelope with a body");
  const pb::Message& body = e.GetReflection()->GetMessage(e, body_field);
  auto tag = [](int field) { return static_cast<std::uint32_t>(field) << 3 | 2u; };  // length-delimited
  std::size_t body_size = body.ByteSizeLong();
  for (const ArrayField& a : arrays) {
    const pb::FieldDescriptor* f = body.GetDescriptor()->FindFieldByNumber(a.field);
    CGC_ASSERT(f != nullptr && f->type() == pb::FieldDescriptor::TYPE_DOUBLE && f->is_packed() &&
                   body.GetReflection()->FieldSize(body, f) == 0,
               "an ArrayField must name an empty packed double field of the body");
    if (a.count == 0) continue;  // an empty packed field is simply absent
    const std::size_t bytes = a.count * sizeof(double);
    body_size += CodedOutputStream::VarintSize32(tag(a.field)) + CodedOutputStream::VarintSize64(bytes) + bytes;
  }
  Envelope head = e;  // everything but the body (which holds no large array)
  head.GetReflection()->ClearField(&head, body_field);
  const std::size_t head_size = head.ByteSizeLong();
  const std::size_t total = head_size + CodedOutputStream::VarintSize32(tag(body_field->number())) +
                            CodedOutputStream::VarintSize64(body_size) + body_size;
  zmq::message_t msg(total);
  {
    pb::io::ArrayOutputStream stream(msg.data(), static_cast<int>(total));
    CodedOutputStream out(&stream);
    head.SerializeWithCachedSizes(&out);
    out.WriteTag(tag(body_field->number()));
    out.WriteVarint64(body_size);
    body.SerializeWithCachedSizes(&out);
    for (const ArrayField& a : arrays) {
      if (a.count == 0) continue;
      const std::size_t bytes = a.count * sizeof(double);
      out.WriteTag(tag(a.field));
      out.WriteVarint64(bytes);
      if (a.data != nullptr) {
        out.WriteRaw(a.data, static_cast<int>(bytes));
        continue;
      }
      std::size_t given = 0;
      a.source([&](std::span<const double> block) {
        given += block.size();
        CGC_ASSERT(given <= a.count, "an ArrayField's source gave more doubles than it said");
        out.WriteRaw(block.data(), static_cast<int>(block.size_bytes()));
      });
      CGC_ASSERT(given == a.count, "an ArrayField's source gave fewer doubles than it said");
    }
    if (out.HadError() || static_cast<std::size_t>(out.ByteCount()) != total)
      throw RunError("cannot encode " + body_name(e) + " with its arrays");
  }
  return msg;
}

/// Decodes and checks version and sequence; fills `in` (kMessage or kInvalid).
void decode(const zmq::message_t& msg, std::uint64_t& last_sequence, Incoming& in);

/// decode() with the traffic counted.
void decode_counted(const zmq::message_t& msg, std::uint64_t& last_sequence, Incoming& in, TrafficStats& stats) {
  const auto t0 = Clock::now();
  decode(msg, last_sequence, in);
  stats.messages_received++;
  stats.bytes_received += msg.size();
  stats.decode_seconds += seconds_since(t0);
}

void decode(const zmq::message_t& msg, std::uint64_t& last_sequence, Incoming& in) {
  if (!in.envelope.ParseFromArray(msg.data(), static_cast<int>(msg.size()))) {
    in.kind = Incoming::Kind::kInvalid;
    in.detail = "undecodable message of " + std::to_string(msg.size()) + " bytes";
    return;
  }
  const Envelope& e = in.envelope;
  if (e.protocol_version() != kProtocolVersion) {
    in.kind = Incoming::Kind::kInvalid;
    in.detail = "protocol version " + std::to_string(e.protocol_version()) + " in " +
                body_name(e) + ", this build speaks version " + std::to_string(kProtocolVersion);
    return;
  }
  if (e.sequence() != last_sequence + 1) {
    in.kind = Incoming::Kind::kInvalid;
    in.detail = "sequence number " + std::to_string(e.sequence()) + " in " + body_name(e) +
                ", expected " + std::to_string(last_sequence + 1);
    return;
  }
  last_sequence = e.sequence();
  in.kind = Incoming::Kind::kMessage;
}

}  // namespace

Millis LinkOptions::effective_heartbeat_timeout() const {
  constexpr std::int64_t kFree = std::int64_t{64} << 20;  // [bytes]
  constexpr double kSlowest = 50e6;                        // [bytes/s]
  if (max_message_bytes >= kWireLimitBytes || max_message_bytes <= kFree) return heartbeat_timeout;
  const double extra = static_cast<double>(max_message_bytes - kFree) / kSlowest;
  return heartbeat_timeout + Millis{static_cast<Millis::rep>(std::ceil(extra * 1000.0))};
}

void keep_large_blocks_in_heap() {
  mallopt(M_MMAP_THRESHOLD, 512 << 20);  // allocate up to 512 MiB from the heap
  mallopt(M_TRIM_THRESHOLD, 128 << 20);  // and keep up to 128 MiB of free heap
}

std::uint64_t largest_message_bytes(std::uint64_t particles, std::uint64_t cells, std::uint64_t other_doubles) {
  constexpr std::uint64_t kPerParticle = 12 * sizeof(double) + 5;  // + a varint particle id
  constexpr std::uint64_t kPerCell = 8 * sizeof(double);
  constexpr std::uint64_t kFixed = 1 << 20;
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max() / 4;  // no overflow below
  if (particles > kMax / kPerParticle || cells > kMax / kPerCell || other_doubles > kMax / sizeof(double))
    return kMax;
  return kFixed + std::max<std::uint64_t>(kImagePart, kPerParticle * particles + kPerCell * cells +
                                                          sizeof(double) * other_doubles);
}

zmq::context_t& context() {
  static zmq::context_t ctx(1);
  return ctx;
}

std::string body_name(Envelope::BodyCase body) {
  const auto* field = Envelope::descriptor()->FindFieldByNumber(static_cast<int>(body));
  if (field == nullptr) return "empty envelope";
  return field->message_type()->name();
}

std::string body_name(const Envelope& e) { return body_name(e.body_case()); }

// ---------------------------------------------------------------- coupler end

CouplerSocket::CouplerSocket(const std::string& requested, const LinkOptions& options)
    : max_message_bytes_(options.max_message_bytes) {
  const std::string endpoint = loopback_by_default(requested);
  require_keys_off_loopback(endpoint, options.curve, "--endpoint");
  socket_ = std::make_unique<zmq::socket_t>(context(), zmq::socket_type::router);
  apply_options(*socket_, options);
  socket_->set(zmq::sockopt::router_mandatory, 1);
  int events = ZMQ_EVENT_DISCONNECTED;
  if (options.curve.enabled()) {
    zap_ = std::make_unique<ZapHandler>(context(), options.curve.clients);  // before bind
    socket_->set(zmq::sockopt::curve_server, 1);
    socket_->set(zmq::sockopt::curve_secretkey, options.curve.secret_key);
    socket_->set(zmq::sockopt::zap_domain, "cgcosim");
    events |= ZMQ_EVENT_HANDSHAKE_FAILED_AUTH | ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
              ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL;
  }
  monitor_ = attach_monitor(*socket_, events);
  try {
    socket_->bind(endpoint);
  } catch (const zmq::error_t& e) {
    throw RunError("coupler cannot bind " + endpoint + ": " + e.what());
  }
  endpoint_ = socket_->get(zmq::sockopt::last_endpoint);
}

namespace {
/// Stops the monitor before either socket closes. Otherwise a closing socket's last
/// events go to a monitor pipe nobody reads, and libzmq's I/O thread blocks on it for
/// good, taking every other socket of the context with it (seen in bench_messaging).
void close_monitored(std::unique_ptr<zmq::socket_t>& socket, std::unique_ptr<zmq::socket_t>& monitor) {
  if (socket) zmq_socket_monitor(socket->handle(), nullptr, 0);
  monitor.reset();
  socket.reset();
}

/// Who a refused connection was: the ZAP handler's lines, or what the event says.
std::string refusal(ZapHandler& zap, const MonitorEvent& ev) {
  std::string all;
  for (const std::string& r : zap.take_refusals()) all += (all.empty() ? "" : "; ") + r;
  if (!all.empty()) return all;
  if (ev.event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL && ev.value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH)
    return "a client without CURVE keys (plaintext)";
  // A plaintext client that saw the mismatch first and hung up; or anything else that
  // connected and closed before its handshake was done.
  if (ev.event == ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL)
    return "a client that broke off its handshake (one without CURVE keys?)";
  char code[16];
  std::snprintf(code, sizeof code, "0x%x", static_cast<unsigned>(ev.value));
  return std::string("a client whose CURVE handshake failed (ZMTP protocol error ") + code +
         "; does it hold this coupler's public key?)";
}
}  // namespace

CouplerSocket::~CouplerSocket() {
  close_monitored(socket_, monitor_);
  zap_.reset();
}

bool CouplerSocket::send(const std::string& peer, Envelope& envelope, std::span<const ArrayField> arrays) {
  const auto t0 = Clock::now();
  envelope.set_protocol_version(kProtocolVersion);
  envelope.set_sequence(++sent_[peer]);
  zmq::message_t body = encode(envelope, arrays);
  const std::size_t bytes = body.size();
  try {
    socket_->send(zmq::buffer(peer), zmq::send_flags::sndmore);
    socket_->send(body, zmq::send_flags::none);
  } catch (const zmq::error_t& e) {
    if (e.num() == EHOSTUNREACH) return false;
    throw RunError("send to " + peer + " failed: " + e.what());
  }
  stats_.messages_sent++;
  stats_.bytes_sent += bytes;
  stats_.encode_seconds += seconds_since(t0);
  return true;
}

Incoming CouplerSocket::receive(Millis deadline) {
  const auto end = Clock::now() + deadline;
  Incoming in;
  for (;;) {
    switch (wait_readable(*socket_, *monitor_, end)) {
      case Ready::kSocket: {
        zmq::message_t id, body;
        (void)socket_->recv(id);
        if (!id.more()) continue;  // malformed: ROUTER always prefixes the routing id
        (void)socket_->recv(body);
        while (body.more()) {  // extra frames are not part of the protocol: drop them
          zmq::message_t extra;
          (void)socket_->recv(extra);
        }
        in.peer = id.to_string();
        // (zmq_msg_gets: null where the transport has no such property, as inproc)
        if (const char* a = zmq_msg_gets(body.handle(), "Peer-Address")) in.address = a;
        if (zap_) {  // the ZAP handler named the role of the key this connection holds
          const char* user = zmq_msg_gets(body.handle(), "User-Id");
          if (user == nullptr || in.peer != user) {
            in.kind = Incoming::Kind::kInvalid;
            in.detail = "routing id '" + in.peer + "' on a connection holding the key of '" +
                        (user ? user : "") + "'";
            return in;
          }
        }
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
        peer_of_fd_[zmq_msg_get(body.handle(), ZMQ_SRCFD)] = in.peer;  // to name a drop
#pragma GCC diagnostic pop
        decode_counted(body, received_[in.peer], in, stats_);
        return in;
      }
      case Ready::kMonitor: {
        const MonitorEvent ev = read_event(*monitor_);
        if (ev.event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH || ev.event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL ||
            ev.event == ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL) {
          in.kind = Incoming::Kind::kRefused;
          in.detail = refusal(*zap_, ev);
          return in;
        }
        auto it = peer_of_fd_.find(ev.value);
        if (ev.event == ZMQ_EVENT_DISCONNECTED && it != peer_of_fd_.end()) {
          in.kind = Incoming::Kind::kPeerLost;
          in.peer = it->second;
          in.detail = closed_because("its connection closed or its heartbeats stopped", max_message_bytes_);
          peer_of_fd_.erase(it);
          return in;
        }
        continue;
      }
      case Ready::kTimeout:
        in.kind = Incoming::Kind::kTimeout;
        return in;
    }
  }
}

void CouplerSocket::forget(const std::string& peer) {
  sent_.erase(peer);
  received_.erase(peer);
}

// ---------------------------------------------------------------- service end

ServiceSocket::ServiceSocket(const std::string& endpoint, const std::string& role,
                             const LinkOptions& options)
    : max_message_bytes_(options.max_message_bytes) {
  require_keys_off_loopback(endpoint, options.curve, "--connect");
  socket_ = std::make_unique<zmq::socket_t>(context(), zmq::socket_type::dealer);
  apply_options(*socket_, options);
  socket_->set(zmq::sockopt::routing_id, role);
  // A DEALER blocks a send while it has no connection (ZeroMQ does not reconnect after
  // refusing an oversized message): give up after the heartbeat timeout instead.
  socket_->set(zmq::sockopt::sndtimeo, static_cast<int>(options.effective_heartbeat_timeout().count()));
  if (options.curve.enabled()) {
    socket_->set(zmq::sockopt::curve_serverkey, options.curve.server_key);
    socket_->set(zmq::sockopt::curve_publickey, options.curve.public_key);
    socket_->set(zmq::sockopt::curve_secretkey, options.curve.secret_key);
  }
  monitor_ = attach_monitor(*socket_, ZMQ_EVENT_HANDSHAKE_SUCCEEDED | ZMQ_EVENT_DISCONNECTED |
                                          ZMQ_EVENT_HANDSHAKE_FAILED_AUTH |
                                          ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL);
  try {
    socket_->connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw RunError(role + " cannot connect to " + endpoint + ": " + e.what());
  }
}

ServiceSocket::~ServiceSocket() { close_monitored(socket_, monitor_); }

void ServiceSocket::send(Envelope& envelope, std::span<const ArrayField> arrays) {
  const auto t0 = Clock::now();
  envelope.set_protocol_version(kProtocolVersion);
  envelope.set_sequence(++sent_);
  zmq::message_t body = encode(envelope, arrays);
  stats_.bytes_sent += body.size();
  if (!socket_->send(body, zmq::send_flags::none))
    throw RunError(closed_because("cannot send " + body_name(envelope) + " to the coupler, no connection for " +
                                      std::to_string(socket_->get(zmq::sockopt::sndtimeo) / 1000.0) + " s",
                                  max_message_bytes_));
  stats_.messages_sent++;
  stats_.encode_seconds += seconds_since(t0);
}

void ServiceSocket::send_raw(const std::string& bytes) {
  socket_->send(zmq::buffer(bytes), zmq::send_flags::none);
}

Incoming ServiceSocket::receive(Millis deadline) {
  const auto end = Clock::now() + deadline;
  Incoming in;
  in.peer = "coupler";
  for (;;) {
    switch (wait_readable(*socket_, *monitor_, end)) {
      case Ready::kSocket: {
        zmq::message_t body;
        (void)socket_->recv(body);
        decode_counted(body, received_, in, stats_);
        return in;
      }
      case Ready::kMonitor: {
        const MonitorEvent ev = read_event(*monitor_);
        // (a connection whose handshake failed was never the coupler's link)
        if (ev.event == ZMQ_EVENT_HANDSHAKE_SUCCEEDED) connected_once_ = true;
        if (ev.event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) {
          in.kind = Incoming::Kind::kRefused;
          in.detail = "the coupler refused this service's key (ZAP status " + std::to_string(ev.value) +
                      "): it was not given this key's public half";
          return in;
        }
        if (ev.event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) {
          in.kind = Incoming::Kind::kRefused;
          in.detail = ev.value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH
                          ? "the coupler and this service disagree on CURVE: one of them was given --keys, the other not"
                          : "the CURVE handshake with the coupler failed: is coupler.pub the coupler's public key?";
          return in;
        }
        if (ev.event == ZMQ_EVENT_DISCONNECTED && connected_once_) {
          in.kind = Incoming::Kind::kPeerLost;
          in.detail = closed_because("its connection to the coupler closed or its heartbeats stopped", max_message_bytes_);
          return in;
        }
        continue;
      }
      case Ready::kTimeout:
        in.kind = Incoming::Kind::kTimeout;
        return in;
    }
  }
}

}  // namespace cgc::plumbing
