#include "plumbing/service_loop.hpp"

#include <unistd.h>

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
                << " --connect ENDPOINT [--log-level debug|info|warn|error] [--timeout SECONDS]\n"
                   "         [--max-message BYTES]\n"
                   "Connects to the coupler at ENDPOINT (ipc://PATH or tcp://HOST:PORT), takes its\n"
                   "Setup and runs until Shutdown. --timeout: how long to wait for the Setup.\n"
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
    socket->send(hello);
    log::info("connected to ", opt.endpoint, ", waiting for Setup");

    Millis deadline(static_cast<long>(opt.timeout * 1000));
    bool set_up = false;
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
          answer(reply, tick);
          break;
        }
        case Envelope::kCheckpoint:
        case Envelope::kRestore:
          send_error(*socket, handler.role(),
                     body_name(e) + " is not supported by " + handler.program());
          break;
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
