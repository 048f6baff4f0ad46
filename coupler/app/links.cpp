#include "app/links.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>

#include "app/link_messages.hpp"
#include "core/log.hpp"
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
};

struct Links::Impl {
  Impl(const std::string& endpoint, double timeout, std::int64_t max_message_bytes)
      : socket(endpoint, options(max_message_bytes)), step_timeout(timeout) {}
  static plumbing::LinkOptions options(std::int64_t max_message_bytes) {
    plumbing::LinkOptions o;
    o.max_message_bytes = max_message_bytes;
    return o;
  }

  plumbing::CouplerSocket socket;
  double step_timeout;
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
    if (!socket.send(p.name, e, arrays)) throw ServiceFailure(describe(p) + " is not connected");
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
  [[noreturn]] void failed(const Peer& p, const wire::Error& e) {
    if (!e.field().empty()) throw InputError(e.field(), e.message() + " (refused by " + describe(p) + ")");
    throw ServiceFailure(describe(p) + " failed: " + e.message());
  }

  /// Waits for `p`'s answer of kind `body` stamped `at`, keeping the other service's
  /// answers that come first; the answer stays valid until the next await.
  const Envelope& await(Peer& p, Envelope::BodyCase body, Tick at) {
    auto check = [&](const Envelope& e) -> const Envelope& {
      if (e.body_case() != body || e.sim_tick() != at)
        throw ServiceFailure("unexpected " + plumbing::body_name(e) + " at tick " +
                             std::to_string(e.sim_tick()) + " from " + describe(p) + "; expected " +
                             (body == Envelope::kState ? "State" : "Fields") + " at tick " +
                             std::to_string(at));
      return e;
    };
    if (!p.early.empty()) {
      taken = std::move(p.early.front());
      p.early.pop_front();
      return check(taken);
    }
    const auto t0 = Clock::now();
    const auto deadline = plumbing::Millis(static_cast<long>(step_timeout * 1000.0));
    for (;;) {
      incoming = socket.receive(deadline -
                                std::chrono::duration_cast<plumbing::Millis>(Clock::now() - t0));
      switch (incoming.kind) {
        case Incoming::Kind::kTimeout:
          throw ServiceFailure("no answer from " + describe(p) + " for " +
                               std::to_string(step_timeout) + " s (run.step_timeout) at " +
                               when(at) + ": it hangs or is far too slow");
        case Incoming::Kind::kPeerLost:
        case Incoming::Kind::kInvalid:
        case Incoming::Kind::kMessage:
          break;
      }
      Peer* sent_by = sender(incoming);
      if (sent_by == nullptr) continue;
      Peer& from = *sent_by;
      if (incoming.kind == Incoming::Kind::kPeerLost)
        throw ServiceFailure(describe(from) + " vanished (" + incoming.detail + ") at " + when(tick));
      if (incoming.kind == Incoming::Kind::kInvalid)
        throw ServiceFailure("invalid message from " + describe(from) + ": " + incoming.detail);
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

Links::Links(const std::string& endpoint, double step_timeout, std::int64_t max_message_bytes)
    : impl_(std::make_unique<Impl>(endpoint, step_timeout, max_message_bytes)) {}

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
  if (m.fluid.needed) require(m.fluid, "model:", scene.fluid.model, "fluid.model");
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

const LinkCosts& FluidLink::costs() const {
  return links_.impl_->fluid.costs;
}

}  // namespace cgc::coupler
