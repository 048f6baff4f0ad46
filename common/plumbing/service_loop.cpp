#include "plumbing/service_loop.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>

#include "core/error.hpp"
#include "core/log.hpp"

namespace cgc::plumbing {
namespace {

using Clock = std::chrono::steady_clock;
namespace wire = cgcosim::wire;

struct Options {
  std::string endpoint;
  std::string keys;  ///< directory of CURVE keys (curve.hpp); "" for none
  log::Level level = log::Level::kInfo;
  double timeout = 60.0;  ///< seconds to wait for Setup
  /// ZMQ_MAXMSGSIZE of the link, fixed when it connects (before Setup tells the sizes):
  /// scripts/run gives the scene's largest message (coupler --check); else the wire's limit.
  std::int64_t max_message = kWireLimitBytes;
};

Options parse(int argc, char** argv, const std::string& program) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw InputError(a, "needs a value");
      return argv[++i];
    };
    if (a == "--connect") {
      o.endpoint = value();
    } else if (a == "--keys") {
      o.keys = value();
    } else if (a == "--log-level") {
      o.level = log::parse_level(value(), "--log-level");
    } else if (a == "--timeout") {
      o.timeout = std::atof(value().c_str());
      if (!(o.timeout > 0.0)) throw InputError("--timeout", "must be a positive number of seconds");
    } else if (a == "--max-message") {
      const double bytes = std::atof(value().c_str());
      if (!(bytes >= 1024.0 && bytes <= static_cast<double>(kWireLimitBytes)))
        throw InputError("--max-message", "must be a number of bytes in [1024, " + std::to_string(kWireLimitBytes) + "]");
      o.max_message = static_cast<std::int64_t>(bytes);
    } else if (a == "--help" || a == "-h") {
      std::cout << "usage: " << program
                << " --connect ENDPOINT [--keys DIR] [--log-level debug|info|warn|error] [--timeout SECONDS]\n"
                   "         [--max-message BYTES]\n"
                   "Connects to the coupler at ENDPOINT (ipc://PATH or tcp://HOST:PORT), takes its\n"
                   "Setup and runs until Shutdown. --timeout: how long to wait for the Setup.\n"
                   "--keys DIR: talk CURVE with the keys DIR/ROLE.key and DIR/coupler.pub (scripts/keys);\n"
                   "required for tcp to a non-loopback address.\n"
                   "--max-message: the largest message taken (coupler --check prints the scene's;\n"
                   "default and most: the wire format's 2 GiB); a larger one ends the run.\n";
      std::exit(kExitOk);
    } else {
      throw InputError(a, "unknown option (use --connect ENDPOINT)");
    }
  }
  if (o.endpoint.empty()) throw InputError("--connect", "missing: the coupler's endpoint");
  return o;
}

/// A fault to play, for the process tests only (tests/process/faults_test.cpp): the
/// environment variable CGCOSIM_TEST_FAULT=ROLE:WHAT:FILE makes the service ROLE, at the
/// first Advance after FILE appears, spin in a busy loop without answering (WHAT = hang)
/// or answer with bytes that are no envelope (WHAT = garbage). Unset in every real run.
struct TestFault {
  std::string what, trigger;
  bool now() const { return !trigger.empty() && access(trigger.c_str(), F_OK) == 0; }
};

TestFault test_fault(const std::string& role) {
  const char* v = std::getenv("CGCOSIM_TEST_FAULT");
  const std::string prefix = role + ":";
  if (v == nullptr || std::string(v).rfind(prefix, 0) != 0) return {};
  const std::string rest = std::string(v).substr(prefix.size());
  const auto colon = rest.find(':');
  if (colon == std::string::npos) return {};
  log::warn("CGCOSIM_TEST_FAULT: will ", rest.substr(0, colon), " once ", rest.substr(colon + 1), " exists");
  return {rest.substr(0, colon), rest.substr(colon + 1)};
}

std::string role_name(wire::Role r) {
  switch (r) {
    case wire::ROLE_DEM: return "dem";
    case wire::ROLE_FLUID: return "fluid";
    case wire::ROLE_COUPLER: return "coupler";
    default: return "unknown";
  }
}

wire::Timing* timing_of(Envelope& e) {
  if (e.has_state()) return e.mutable_state()->mutable_timing();
  if (e.has_fields()) return e.mutable_fields()->mutable_timing();
  return nullptr;
}

void send_error(ServiceSocket& socket, wire::Role role, const std::string& message, const std::string& field = "") {
  Envelope e;
  e.mutable_error()->set_role(role);
  e.mutable_error()->set_message(message);
  e.mutable_error()->set_field(field);
  socket.send(e);
}

}  // namespace

void ServiceHandler::restore(std::string_view, Reply&) {
  throw RunError(program() + " does not restore checkpoints");
}

int run_service(int argc, char** argv, ServiceHandler& handler) {
  const std::string role = role_name(handler.role());
  log::init(role);
  keep_large_blocks_in_heap();
  Options opt;
  try {
    opt = parse(argc, argv, handler.program());
  } catch (const InputError& e) {
    log::error(e.what());
    return kExitBadInput;
  }
  log::init(role, opt.level);

  std::unique_ptr<ServiceSocket> socket;
  const auto start = Clock::now();
  double compute = 0.0;  // handler seconds since the last answer
  auto timed = [&](auto&& fn) {
    const auto t0 = Clock::now();
    fn();
    compute += std::chrono::duration<double>(Clock::now() - t0).count();
  };
  auto answer = [&](Reply& r, Tick tick) {
    Envelope& e = r.envelope;
    e.set_sim_tick(tick);
    if (wire::Timing* t = timing_of(e)) {
      t->set_compute_seconds(compute);
      t->set_total_seconds(std::chrono::duration<double>(Clock::now() - start).count());
    }
    compute = 0.0;
    socket->send(e, r.arrays);
  };

  try {
    LinkOptions link;
    if (!opt.keys.empty()) link.curve = read_keys(opt.keys, role);
    link.max_message_bytes = opt.max_message;
    socket = std::make_unique<ServiceSocket>(opt.endpoint, role, link);
    Envelope hello;
    auto* h = hello.mutable_hello();
    h->set_role(handler.role());
    h->set_program(handler.program());
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    h->set_host(host);
    h->set_pid(getpid());
    for (const std::string& c : handler.capabilities()) h->add_capabilities(c);
    const std::string format = handler.checkpoint_format();
    if (!format.empty()) h->add_capabilities("checkpoint");
    socket->send(hello);
    log::info("connected to ", opt.endpoint, ", waiting for Setup");

    const TestFault fault = test_fault(role);
    Millis deadline(static_cast<long>(opt.timeout * 1000));
    bool set_up = false;
    std::string restore_image;     // the parts of a Restore so far
    std::uint32_t restore_parts = 0;
    Tick tick = 0;
    for (;;) {
      Incoming in = socket->receive(deadline);
      if (in.kind == Incoming::Kind::kTimeout) {
        log::error("no message from the coupler for ", deadline.count() / 1000.0,
                   " s; stopping");
        return kExitRunFailed;
      }
      if (in.kind == Incoming::Kind::kPeerLost) {
        log::error("the coupler is gone (", in.detail, "); stopping");
        return kExitRunFailed;
      }
      if (in.kind == Incoming::Kind::kRefused) {  // ZeroMQ does not try again
        log::error(in.detail, "; stopping");
        return kExitRunFailed;
      }
      if (in.kind == Incoming::Kind::kInvalid) {
        send_error(*socket, handler.role(), in.detail);
        log::error(in.detail);
        return kExitRunFailed;
      }
      const Envelope& e = in.envelope;
      switch (e.body_case()) {
        case Envelope::kSetup: {
          if (set_up) throw RunError("a second Setup arrived");
          Reply reply;
          timed([&] { handler.setup(e.setup(), reply); });
          if (e.setup().receive_timeout_seconds() > 0.0)
            deadline = Millis(static_cast<long>(e.setup().receive_timeout_seconds() * 1000));
          set_up = true;
          answer(reply, 0);
          break;
        }
        case Envelope::kForces:
        case Envelope::kExchange:
          if (!set_up) throw RunError(body_name(e) + " before Setup");
          timed([&] { handler.accept(e); });
          break;
        case Envelope::kAdvance: {
          if (!set_up) throw RunError("Advance before Setup");
          const Tick until = e.advance().until_tick();
          if (e.sim_tick() != tick || until <= tick)
            throw RunError("Advance from tick " + std::to_string(e.sim_tick()) + " to " +
                           std::to_string(until) + ", but this service is at tick " +
                           std::to_string(tick));
          Reply reply;
          timed([&] { handler.advance(tick, e.advance(), reply); });
          tick = until;
          if (fault.what == "hang" && fault.now()) {
            volatile bool spin = true;  // a volatile read each turn: a loop the compiler keeps
            while (spin) {
            }
          }
          if (fault.what == "garbage" && fault.now()) {
            socket->send_raw("\xff\xff\xff\xff not an envelope");
            break;
          }
          answer(reply, tick);
          break;
        }
        case Envelope::kCheckpoint: {
          if (!set_up) throw RunError("Checkpoint before Setup");
          if (format.empty()) throw RunError("Checkpoint, but " + handler.program() + " offers no checkpoints");
          if (e.sim_tick() != tick)
            throw RunError("Checkpoint at tick " + std::to_string(e.sim_tick()) + ", but this service is at tick " +
                           std::to_string(tick));
          const std::string image = handler.checkpoint();
          const std::size_t parts = std::max<std::size_t>(1, (image.size() + kImagePart - 1) / kImagePart);
          for (std::size_t k = 0; k < parts; ++k) {
            Envelope reply;
            reply.set_sim_tick(tick);
            wire::CheckpointState* c = reply.mutable_checkpoint_state();
            c->set_format(format);
            c->set_state(image.substr(k * kImagePart, kImagePart));
            c->set_part(static_cast<std::uint32_t>(k));
            c->set_parts(static_cast<std::uint32_t>(parts));
            socket->send(reply);
          }
          log::info("checkpoint at tick ", tick, " (", image.size(), " bytes in ", parts, " parts)");
          break;
        }
        case Envelope::kRestore: {
          const wire::Restore& r = e.restore();
          if (!set_up || tick != 0) throw RunError("Restore must follow Setup, before any Advance");
          if (r.format() != format)
            throw RunError("a checkpoint of layout '" + r.format() + "', but " + handler.program() + " reads '" +
                           format + "'");
          if (e.sim_tick() < 0) throw RunError("Restore at a negative tick");
          if (r.parts() == 0 || r.part() != restore_parts || r.part() >= r.parts())
            throw RunError("Restore part " + std::to_string(r.part()) + " of " + std::to_string(r.parts()) +
                           ", expected part " + std::to_string(restore_parts));
          restore_image += r.state();
          if (++restore_parts < r.parts()) break;  // more to come
          Reply reply;
          timed([&] { handler.restore(restore_image, reply); });
          restore_image.clear();
          restore_image.shrink_to_fit();
          tick = e.sim_tick();
          log::info("restored the checkpoint at tick ", tick);
          answer(reply, tick);
          break;
        }
        case Envelope::kShutdown:
          log::info("shutdown at tick ", tick, " (", e.shutdown().reason(), ")");
          return kExitOk;
        case Envelope::kError:
          log::error("the coupler stopped the run: ", e.error().message());
          return kExitRunFailed;
        default:
          throw RunError("unexpected " + body_name(e) + " from the coupler");
      }
    }
  } catch (const std::exception& ex) {
    // Bad input (a scene setting this service refuses) names its scene key, so that the
    // coupler reports it as such (exit 2).
    const auto* bad = dynamic_cast<const InputError*>(&ex);
    log::error(ex.what());
    if (socket) {
      try {
        if (bad)
          send_error(*socket, handler.role(), bad->message(), bad->field());
        else
          send_error(*socket, handler.role(), ex.what());
      } catch (...) {
      }
    }
    return bad ? kExitBadInput : kExitRunFailed;
  }
}

}  // namespace cgc::plumbing
