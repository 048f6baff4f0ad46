#include "app/links.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <thread>

#include "app/link_messages.hpp"
#include "core/log.hpp"
#include "core/text.hpp"
#include "plumbing/transport.hpp"

namespace cgc::coupler {

namespace wire = cgcosim::wire;
using plumbing::Envelope;
using plumbing::Incoming;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The deadline of an answer (docs/PROTOCOL.md, Deadlines): kDeadlineFactor times the
/// longest step the service has taken so far, at least the floor, at most
/// run.step_timeout; run.step_timeout until it has answered one step. The floor is the
/// link's heartbeat bound (LinkOptions::loss_bound: 3 s by default) and kDeadlineMargin, so that
/// a peer lost with its link (a cut cable, a vanished host) is reported as lost by its
/// heartbeats, never first as a late answer; the deadline is for a peer that answers
/// heartbeats and not its Advance.
constexpr double kDeadlineMargin = 0.5;  // [s]
constexpr double kDeadlineFactor = 10.0;

/// The state letter of process `pid` in /proc (R, S, D, T, t, Z...); 0 when there is none.
char process_state(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return 0;
  const auto paren = stat.rfind(')');  // the name may hold spaces and parentheses
  return paren == std::string::npos || paren + 2 >= stat.size() ? 0 : stat[paren + 2];
}

/// A routing id as text for a log (ZeroMQ's own ids are binary).
std::string printable(const std::string& id) {
  std::string out;
  for (unsigned char c : id.substr(0, 64)) {
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char b[5];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    }
  }
  return out;
}

/// The capabilities of `hello` that start with `prefix`, without it.
std::vector<std::string> offered(const wire::Hello& hello, const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& c : hello.capabilities())
    if (c.rfind(prefix, 0) == 0) out.push_back(c.substr(prefix.size()));
  return out;
}

}  // namespace

/// One service as the coupler knows it.
struct Peer {
  explicit Peer(std::string routing_id)
      : name(std::move(routing_id)), who(name == "dem" ? "dem_service" : "fluid_service") {}
  std::string name;  ///< routing id: "dem" or "fluid"
  std::string who;   ///< how messages name it (describe())
  bool needed = false;
  bool connected = false;
  wire::Hello hello;
  LinkCosts costs;
  std::size_t count = 0;       ///< particles (dem) or cells (fluid) of its arrays
  std::deque<Envelope> early;  ///< its answers that came while another was awaited
  bool local = false;          ///< on this host (same host name, over ipc or loopback)
  bool asking = false;         ///< a Setup or Advance it has not answered yet
  bool asked_step = false;     ///< ... and it was an Advance
  Clock::time_point asked;     ///< when it was sent
  double longest = 0.0;        ///< its longest answer to an Advance so far [s]
};

struct Links::Impl {
  Impl(const std::string& endpoint, double timeout, std::int64_t max_message_bytes, const std::string& keys_dir)
      : options(link_options(max_message_bytes, keys_dir)),
        socket(endpoint, options),
        step_timeout(timeout),
        deadline_floor(std::chrono::duration<double>(options.loss_bound()).count() + kDeadlineMargin) {}

  static plumbing::LinkOptions link_options(std::int64_t max_message_bytes, const std::string& keys_dir) {
    plumbing::LinkOptions o;
    o.max_message_bytes = max_message_bytes;
    if (!keys_dir.empty()) o.curve = plumbing::read_keys(keys_dir, "coupler");
    return o;
  }

  plumbing::LinkOptions options;
  plumbing::CouplerSocket socket;
  double step_timeout;
  double deadline_floor;  ///< [s]
  Peer dem{"dem"}, fluid{"fluid"};
  Tick tick = 0;              ///< of the last message sent, for messages about failures
  double tick_seconds = 0.0;  ///< the DEM's step, once known
  Incoming incoming;          ///< the last message received (answers are read in place)
  Envelope taken;             ///< an early answer, moved out of its queue

  std::uint64_t dropped = 0;  ///< messages and events from processes not in the run

  /// The service of routing id `name`, or nullptr for a name that is neither.
  Peer* find(const std::string& name) {
    if (name == "dem") return &dem;
    if (name == "fluid") return &fluid;
    return nullptr;
  }

  /// The connected service that sent `in`, or nullptr (after logging it) when the sender
  /// is no service of this run: an unknown name, or one the run does not have (a fluid in
  /// a DEM-only run, any before its Hello). Its message is dropped; the run goes on.
  Peer* sender(const Incoming& in) {
    Peer* p = find(in.peer);
    if (p != nullptr && p->connected) return p;
    // The first ten, then one in every power of ten: a flood does not flood the log.
    const std::string n = std::to_string(++dropped);
    if (dropped <= 10 || (n[0] == '1' && n.find_first_not_of('0', 1) == std::string::npos))
      log::warn("dropped ", in.kind == Incoming::Kind::kMessage ? plumbing::body_name(in.envelope) : in.detail,
                " from a process calling itself '", printable(in.peer), "', which is not a service of this run (",
                dropped, " dropped so far)");
    return nullptr;
  }

  /// How messages name `p`: its program, pid and host once it has said Hello.
  const std::string& describe(const Peer& p) const { return p.who; }

  /// A tick as simulated time, for messages.
  std::string when(Tick t) const {
    return "t = " + std::to_string(static_cast<double>(t) * tick_seconds) + " s";
  }

  void send(Peer& p, Envelope& e, std::span<const plumbing::ArrayField> arrays = {}) {
    if (!socket.send(p.name, e, arrays)) {  // gone before its socket's events said so
      last_word(p);
      if (!p.connected) throw ServiceFailure(describe(p) + " is not connected");
      throw ServiceFailure(describe(p) + " " + fate(p) + " at " + when(tick));
    }
    if (e.has_setup() || e.has_advance()) {
      p.asking = true;
      p.asked_step = e.has_advance();
      p.asked = Clock::now();
    }
  }

  /// `p` has answered: its step time counts towards its deadline.
  void answered(Peer& p) {
    if (!p.asking) return;
    if (p.asked_step) p.longest = std::max(p.longest, since(p.asked));
    p.asking = false;
  }

  /// How long `p` may take to answer what it was asked.
  double deadline(const Peer& p) const {
    if (!p.asked_step || p.longest <= 0.0) return step_timeout;
    return std::min(step_timeout, std::max(deadline_floor, kDeadlineFactor * p.longest));
  }

  /// What became of `p`, whose connection has closed or whose heartbeats stopped: on this
  /// host its process tells (gone or a zombie: it died; stopped; alive but silent).
  std::string fate(const Peer& p) const {
    if (!p.local || p.hello.pid() <= 0)
      return "vanished: its connection closed or its heartbeats stopped (" +
             std::string(p.local ? "no pid" : "on another host, so whether it died is not known here") + ")";
    // The kernel closes a dying process's sockets a moment before it becomes a zombie.
    for (int i = 0; i < 50; ++i) {
      const char s = process_state(static_cast<int>(p.hello.pid()));
      if (s == 0 || s == 'Z' || s == 'X') return "died";
      if (s == 'T' || s == 't')
        return "stopped answering: its heartbeats timed out and the process is stopped (SIGSTOP or a debugger)";
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return "stopped answering: its heartbeats timed out, the process still exists";
  }

  /// Whether `p`'s process is still there, for messages about a missed deadline.
  std::string alive_or_not(const Peer& p) const {
    if (!p.local || p.hello.pid() <= 0) return "";
    const char s = process_state(static_cast<int>(p.hello.pid()));
    if (s == 0 || s == 'Z') return "; the process is gone";
    if (s == 'T' || s == 't') return "; the process is stopped";
    return "; the process is alive (state " + std::string(1, s) + ")";
  }

  void send_advance(Peer& p, Tick from, Tick until, bool with_angular_velocity = false, bool hold = false) {
    Envelope a;
    a.set_sim_tick(from);
    a.mutable_advance()->set_until_tick(until);
    if (with_angular_velocity) a.mutable_advance()->set_with_angular_velocity(true);
    if (hold) a.mutable_advance()->set_hold(true);
    tick = from;
    send(p, a);
  }

  /// An Error from a service: bad input when it names a scene key (exit 2), else a failure.
  /// Throws the Error that `p` sent before it went, if one is still queued: a service that
  /// refuses a message part-way through a multi-part one (a Restore's first part of a
  /// checkpoint it cannot read) says why and exits before the rest is sent, and the
  /// failed send would otherwise report only that it died. The run stops either way, so
  /// the other messages read here are dropped.
  void last_word(const Peer& p) {
    for (int k = 0; k < 8; ++k) {
      const Incoming in = socket.receive(plumbing::Millis(k == 0 ? 50 : 0));
      if (in.kind == Incoming::Kind::kTimeout) return;
      if (in.kind == Incoming::Kind::kMessage && in.peer == p.name && in.envelope.has_error())
        failed(p, in.envelope.error());
    }
  }

  [[noreturn]] void failed(const Peer& p, const wire::Error& e) {
    if (!e.field().empty()) throw InputError(e.field(), e.message() + " (refused by " + describe(p) + ")");
    throw ServiceFailure(describe(p) + " failed: " + e.message());
  }

  void send_checkpoint(Peer& p, Tick at) {
    Envelope e;
    e.set_sim_tick(at);
    e.mutable_checkpoint();
    tick = at;
    send(p, e);
  }

  /// The image in its parts (CheckpointState.part, parts), joined.
  ServiceImage await_image(Peer& p, Tick at) {
    ServiceImage image;
    for (std::uint32_t k = 0, parts = 1; k < parts; ++k) {
      const wire::CheckpointState& c = await(p, Envelope::kCheckpointState, at).checkpoint_state();
      if (k == 0) {
        parts = c.parts();
        image.format = c.format();
      }
      if (c.part() != k || c.parts() != parts || parts == 0 || c.format() != image.format)
        throw ServiceFailure(describe(p) + " sent checkpoint part " + std::to_string(c.part()) + " of " +
                             std::to_string(c.parts()) + ", expected part " + std::to_string(k) + " of " +
                             std::to_string(parts));
      image.state += c.state();
    }
    return image;
  }

  void send_restore(Peer& p, Tick at, const ServiceImage& image) {
    const std::size_t n = image.state.size();
    const std::size_t parts = std::max<std::size_t>(1, (n + plumbing::kImagePart - 1) / plumbing::kImagePart);
    tick = at;
    for (std::size_t k = 0; k < parts; ++k) {
      Envelope e;
      e.set_sim_tick(at);
      wire::Restore* r = e.mutable_restore();
      r->set_format(image.format);
      r->set_state(image.state.substr(k * plumbing::kImagePart, plumbing::kImagePart));
      r->set_part(static_cast<std::uint32_t>(k));
      r->set_parts(static_cast<std::uint32_t>(parts));
      send(p, e);
    }
  }

  /// Waits for `p`'s answer of kind `body` stamped `at`, keeping the other service's
  /// answers that come first; the answer stays valid until the next await.
  const Envelope& await(Peer& p, Envelope::BodyCase body, Tick at) {
    auto check = [&](const Envelope& e) -> const Envelope& {
      if (e.body_case() != body || e.sim_tick() != at)
        throw ServiceFailure("unexpected " + plumbing::body_name(e) + " at tick " +
                             std::to_string(e.sim_tick()) + " from " + describe(p) + "; expected " +
                             plumbing::body_name(body) + " at tick " + std::to_string(at));
      return e;
    };
    if (!p.early.empty()) {
      taken = std::move(p.early.front());
      p.early.pop_front();
      return check(taken);
    }
    const auto t0 = Clock::now();
    const double limit = deadline(p);
    const auto end = (p.asking ? p.asked : t0) + std::chrono::duration_cast<Clock::duration>(
                                                      std::chrono::duration<double>(limit));
    for (;;) {
      incoming = socket.receive(std::max(plumbing::Millis(0),
                                         std::chrono::duration_cast<plumbing::Millis>(end - Clock::now())));
      switch (incoming.kind) {
        case Incoming::Kind::kTimeout: {
          const std::string why =
              limit < step_timeout
                  ? " (the deadline: " + short_text(kDeadlineFactor) + " x its longest step so far, " +
                        short_text(p.longest) + " s, at least " + short_text(deadline_floor) +
                        " s, the link's heartbeat bound and " + short_text(kDeadlineMargin) + " s)"
                  : " (run.step_timeout)";
          throw ServiceFailure(describe(p) + " stopped answering: no answer for " + short_text(limit) + " s" +
                               why + " at " + when(at) + alive_or_not(p));
        }
        case Incoming::Kind::kRefused:  // a stranger: the run goes on
          log::warn("refused a connection to ", socket.endpoint(), ": ", incoming.detail);
          continue;
        case Incoming::Kind::kPeerLost:
        case Incoming::Kind::kInvalid:
        case Incoming::Kind::kMessage:
          break;
      }
      Peer* sent_by = sender(incoming);
      if (sent_by == nullptr) continue;
      Peer& from = *sent_by;
      if (incoming.kind == Incoming::Kind::kPeerLost)
        throw ServiceFailure(describe(from) + " " + fate(from) + " at " + when(tick) + " (" + incoming.detail + ")");
      if (incoming.kind == Incoming::Kind::kInvalid)
        throw ServiceFailure("invalid message from " + describe(from) + ": " + incoming.detail);
      answered(from);
      if (incoming.envelope.has_error()) failed(from, incoming.envelope.error());
      if (&from != &p) {  // the other service answered first: keep it for later
        // A service has at most one request open; a few answers ahead is a broken one.
        constexpr std::size_t kMaxEarly = 4;
        if (from.early.size() >= kMaxEarly)
          throw ServiceFailure(describe(from) + " sent more than " + std::to_string(kMaxEarly) +
                               " answers that were not awaited (the last: " + plumbing::body_name(incoming.envelope) +
                               ")");
        from.early.push_back(std::move(incoming.envelope));
        continue;
      }
      p.costs.wait_seconds += since(t0);
      return check(incoming.envelope);
    }
  }
};

Links::Links(const std::string& endpoint, double step_timeout, std::int64_t max_message_bytes,
             const std::string& keys_dir)
    : impl_(std::make_unique<Impl>(endpoint, step_timeout, max_message_bytes, keys_dir)) {}

Links::~Links() = default;

const std::string& Links::endpoint() const {
  return impl_->socket.endpoint();
}

void Links::handshake(const Scene& scene, double connect_timeout) {
  Impl& m = *impl_;
  m.dem.needed = true;
  m.fluid.needed = scene.needs_fluid();
  const auto t0 = Clock::now();
  const auto limit = plumbing::Millis(static_cast<long>(connect_timeout * 1000.0));
  auto missing = [&] {
    return (m.dem.needed && !m.dem.connected) || (m.fluid.needed && !m.fluid.connected);
  };
  while (missing()) {
    const auto left = limit - std::chrono::duration_cast<plumbing::Millis>(Clock::now() - t0);
    Incoming in = m.socket.receive(std::max(left, plumbing::Millis(0)));
    if (in.kind == Incoming::Kind::kTimeout) {
      std::string who;
      if (m.dem.needed && !m.dem.connected) who += "dem_service";
      if (m.fluid.needed && !m.fluid.connected)
        who += std::string(who.empty() ? "" : " and ") + "fluid_service";
      throw ServiceFailure(who + " did not connect to " + m.socket.endpoint() + " within " +
                           std::to_string(connect_timeout) + " s (run.connect_timeout)");
    }
    if (in.kind == Incoming::Kind::kRefused) {
      // While services are awaited, a refused client is almost surely one of them holding
      // the wrong key (or none): say so now rather than after run.connect_timeout.
      std::string who;
      if (m.dem.needed && !m.dem.connected) who += "dem_service";
      if (m.fluid.needed && !m.fluid.connected) who += std::string(who.empty() ? "" : " or ") + "fluid_service";
      throw ServiceFailure("refused " + in.detail + " at " + m.socket.endpoint() + " (" + who +
                           " with the wrong key?); the run needs every service to hold the key whose public half "
                           "the coupler was given (--keys, scripts/keys)");
    }
    auto answer_error = [&](const std::string& why) {
      Envelope err;
      err.mutable_error()->set_role(wire::ROLE_COUPLER);
      err.mutable_error()->set_message(why);
      m.socket.send(in.peer, err);
    };
    Peer* named = m.find(in.peer);
    if (named == nullptr || !named->needed) {  // not a service of this run: told, dropped
      if (m.sender(in) == nullptr && in.kind == Incoming::Kind::kMessage)
        answer_error(named == nullptr ? "only dem and fluid take part in a run" : "this scene runs no " + named->who);
      continue;
    }
    if (in.kind == Incoming::Kind::kPeerLost) {
      if (named->connected) throw ServiceFailure(in.peer + " disconnected during the handshake");
      (void)m.sender(in);  // a connection that never said Hello: logged, dropped
      continue;
    }
    auto refuse = [&](const std::string& why) {
      answer_error(why);
      throw ServiceFailure("refused " + in.peer + ": " + why);
    };
    if (in.kind == Incoming::Kind::kInvalid) refuse(in.detail);
    if (!in.envelope.has_hello())
      refuse("expected Hello first, got " + plumbing::body_name(in.envelope));
    Peer& p = *named;
    const wire::Hello& h = in.envelope.hello();
    const wire::Role want = &p == &m.dem ? wire::ROLE_DEM : wire::ROLE_FLUID;
    if (h.role() != want)
      refuse("routing id '" + in.peer + "' but role " + wire::Role_Name(h.role()));
    if (p.connected) refuse("a second " + m.describe(p) + " connected");
    p.connected = true;
    p.hello = h;
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    p.local = h.host() == host && (m.socket.endpoint().rfind("ipc://", 0) == 0 ||
                                   plumbing::is_loopback_host(in.address));
    if (!h.program().empty())
      p.who += " (" + h.program() + ", pid " + std::to_string(h.pid()) + " on " + h.host() + ")";
    log::info(m.describe(p), " connected");
  }
  // The scene's models against what the services offer.
  auto require = [&](const Peer& p, const std::string& prefix, const std::string& want,
                     const char* key) {
    const std::vector<std::string> names = offered(p.hello, prefix);
    if (std::find(names.begin(), names.end(), want) != names.end()) return;
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError(
        key, "'" + want + "' is not offered by " + m.describe(p) + " (it offers: " + list + ")");
  };
  require(m.dem, "contact:", scene.dem.contact_law, "dem.contact_law");
  // A DEM program that names its engine (engine:NAME) must be the scene's; and what a scene
  // asks beyond the contact law must be offered (dem_lammps offers neither).
  if (!offered(m.dem.hello, "engine:").empty()) require(m.dem, "engine:", scene.dem.engine, "dem.engine");
  auto needs = [&](bool asked, const char* capability, const char* key) {
    if (!asked) return;
    const auto& c = m.dem.hello.capabilities();
    if (std::find(c.begin(), c.end(), capability) == c.end())
      throw InputError(key, "needs a DEM that offers '" + std::string(capability) + "', and " + m.describe(m.dem) +
                                " does not (dem.engine: native does)");
  };
  needs(scene.run.skip.sleep, "sleep", "run.skip.sleep");
  needs(scene.coupling.linearised_drag, "linearised_drag", "coupling.linearised_drag");
  for (std::size_t f = 0; f < 6; ++f) needs(!scene.dem.walls[f], "open_faces", kWallKeys[f]);
  if (m.fluid.needed) require(m.fluid, "model:", scene.fluid.model, "fluid.model");
}

bool Links::checkpoints() const {
  for (const Peer* p : {&impl_->dem, &impl_->fluid}) {
    if (!p->needed) continue;
    const auto& c = p->hello.capabilities();
    if (std::find(c.begin(), c.end(), "checkpoint") == c.end()) return false;
  }
  return true;
}

void Links::stop(Tick tick, const std::string& reason) {
  for (Peer* p : {&impl_->dem, &impl_->fluid}) {
    if (!p->connected) continue;
    Envelope e;
    e.set_sim_tick(tick);
    e.mutable_shutdown()->set_reason(reason);
    impl_->socket.send(p->name, e);
  }
}

LinkTraffic Links::traffic() const {
  const plumbing::TrafficStats& t = impl_->socket.stats();
  return {t.messages_sent, t.messages_received, t.bytes_sent, t.bytes_received, t.encode_seconds};
}

namespace {

void stamp_setup(const Scene& scene, Envelope& e) {
  wire::Setup* s = e.mutable_setup();
  s->set_scene_hash(scene.hash);
  s->set_receive_timeout_seconds(scene.run.step_timeout + 10.0);
}

}  // namespace

void DemLink::send_setup(const Scene& scene) {
  Envelope e;
  stamp_setup(scene, e);
  messages::dem_setup(scene, e.mutable_setup()->mutable_dem());
  links_.impl_->dem.count = scene.particles.size();
  links_.impl_->send(links_.impl_->dem, e);
}

DemStep DemLink::await_setup(const Scene& scene, DemState& into) {
  Links::Impl& m = *links_.impl_;
  const Envelope& e = m.await(m.dem, Envelope::kState, 0);
  messages::take_state(e.state(), m.dem.count, true, m.describe(m.dem), into);
  m.dem.costs.compute_seconds += into.compute_seconds;
  if (!e.state().has_step())
    throw ServiceFailure(m.describe(m.dem) +
                         " answered Setup without the step it chose (State.step)");
  const DemStep step =
      messages::take_step(e.state().step(), scene.coupling.interval, m.describe(m.dem));
  m.tick_seconds = step.time_step;
  return step;
}

void DemLink::send_forces(Tick tick, const ForcesOut& f) {
  Envelope e;
  e.set_sim_tick(tick);
  wire::Forces* body = e.mutable_forces();
  if (f.partial) {
    body->set_partial(true);
    body->mutable_changed()->Add(f.changed.begin(), f.changed.end());
  }
  const plumbing::ArrayField all[] = {{wire::Forces::kForceFieldNumber, f.force},
                                      {wire::Forces::kBetaFieldNumber, f.beta},
                                      {wire::Forces::kGasVelocityFieldNumber, f.gas_velocity}};
  links_.impl_->send(links_.impl_->dem, e, std::span(all, f.beta.empty() ? 1 : 3));
}

void DemLink::advance(Tick from, Tick until, bool with_angular_velocity) {
  links_.impl_->send_advance(links_.impl_->dem, from, until, with_angular_velocity);
}

void DemLink::await_state(Tick tick, DemState& into) {
  Links::Impl& m = *links_.impl_;
  const Envelope& e = m.await(m.dem, Envelope::kState, tick);
  messages::take_state(e.state(), m.dem.count, false, m.describe(m.dem), into);
  m.dem.costs.compute_seconds += into.compute_seconds;
}

void DemLink::request_checkpoint(Tick tick) { links_.impl_->send_checkpoint(links_.impl_->dem, tick); }

ServiceImage DemLink::await_checkpoint(Tick tick) { return links_.impl_->await_image(links_.impl_->dem, tick); }

void DemLink::restore(Tick tick, const ServiceImage& image, DemState& into) {
  Links::Impl& m = *links_.impl_;
  m.send_restore(m.dem, tick, image);
  const Envelope& e = m.await(m.dem, Envelope::kState, tick);
  messages::take_state(e.state(), m.dem.count, false, m.describe(m.dem), into);
}

const LinkCosts& DemLink::costs() const {
  return links_.impl_->dem.costs;
}

void FluidLink::send_setup(const Scene& scene, const TimeBase& time) {
  Envelope e;
  stamp_setup(scene, e);
  messages::fluid_setup(scene, time, e.mutable_setup()->mutable_fluid());
  links_.impl_->fluid.count =
      static_cast<std::size_t>(scene.fluid.cells[0]) * scene.fluid.cells[1] * scene.fluid.cells[2];
  links_.impl_->send(links_.impl_->fluid, e);
}

void FluidLink::send_exchange(Tick tick, const ExchangeOut& x) {
  Envelope e;
  e.set_sim_tick(tick);
  e.mutable_exchange();
  const plumbing::ArrayField arrays[] = {
      {wire::Exchange::kPorosityFieldNumber, x.porosity},
      {wire::Exchange::kSolidVelocityFieldNumber, x.solid_velocity},
      {wire::Exchange::kBetaFieldNumber, x.beta}};
  links_.impl_->send(links_.impl_->fluid, e, arrays);
}

void FluidLink::advance(Tick from, Tick until) {
  links_.impl_->send_advance(links_.impl_->fluid, from, until);
}

void FluidLink::hold(Tick from, Tick until) {
  links_.impl_->send_advance(links_.impl_->fluid, from, until, false, true);
}

void FluidLink::await_fields(Tick tick, GasState& into) {
  Links::Impl& m = *links_.impl_;
  const Envelope& e = m.await(m.fluid, Envelope::kFields, tick);
  messages::take_fields(e.fields(), m.fluid.count, m.describe(m.fluid), into);
  m.fluid.costs.compute_seconds += into.compute_seconds;
}

void FluidLink::request_checkpoint(Tick tick) { links_.impl_->send_checkpoint(links_.impl_->fluid, tick); }

ServiceImage FluidLink::await_checkpoint(Tick tick) {
  return links_.impl_->await_image(links_.impl_->fluid, tick);
}

void FluidLink::restore(Tick tick, const ServiceImage& image, GasState& into) {
  Links::Impl& m = *links_.impl_;
  m.send_restore(m.fluid, tick, image);
  const Envelope& e = m.await(m.fluid, Envelope::kFields, tick);
  messages::take_fields(e.fields(), m.fluid.count, m.describe(m.fluid), into);
}

const LinkCosts& FluidLink::costs() const {
  return links_.impl_->fluid.costs;
}

}  // namespace cgc::coupler
