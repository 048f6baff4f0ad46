// One full coupling exchange over the real transport: the DEM's State out (positions and
// velocities), Forces back, the fluid's Exchange out and Fields back on a 10 x 30 x 10
// grid, with Advance messages, encoding, decoding and the receivers' array checks, in the
// order of the serial scheme (full_exchange) and of the parallel one (parallel_exchange);
// round_trip is the floor under both, one empty Advance and answer. The services are
// threads here, but the sockets are real ipc:// or tcp:// loopback sockets, and the
// arrays go out as the services and the coupler send them (ArrayField).
//
//   build/bench/messaging/bench_messaging --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <thread>

#include "core/vec3.hpp"
#include "plumbing/arrays.hpp"
#include "plumbing/transport.hpp"

namespace {

using namespace cgc;
using namespace cgc::plumbing;

constexpr std::size_t kCells = 10 * 30 * 10;

// A service thread: takes data messages, answers each Advance with a prebuilt answer
// (re-packed from its arrays every time, as a real service does), stops on Shutdown.
void serve(const std::string& endpoint, const std::string& role, std::size_t particles) {
  ServiceSocket s(endpoint, role);
  Envelope hello;
  hello.mutable_hello();
  s.send(hello);
  const std::vector<Vec3> x(particles, Vec3{0.05, 0.1, 0.05}), v(particles, Vec3{0.0, 0.01, 0.0});
  const std::vector<Vec3> u(kCells, Vec3{0.0, 1.0, 0.0}), dp(kCells, Vec3{0.0, -5000.0, 0.0});
  const std::vector<double> p(kCells, 100.0);
  for (;;) {
    Incoming in = s.receive(Millis(30000));
    if (in.kind != Incoming::Kind::kMessage || in.envelope.has_shutdown()) return;
    const Envelope& e = in.envelope;
    if (e.has_forces()) (void)get_vec3(e.forces().force(), particles, "force");
    if (e.has_exchange()) (void)get_scalars(e.exchange().porosity(), kCells, "porosity");
    if (!e.has_advance()) continue;
    Envelope a;
    a.set_sim_tick(e.advance().until_tick());
    if (role == "dem") {
      a.mutable_state();
      const ArrayField arrays[] = {{cgcosim::wire::State::kPositionFieldNumber, x},
                                   {cgcosim::wire::State::kVelocityFieldNumber, v}};
      s.send(a, arrays);
    } else {
      a.mutable_fields();
      const ArrayField arrays[] = {{cgcosim::wire::Fields::kVelocityFieldNumber, u},
                                   {cgcosim::wire::Fields::kPressureFieldNumber, p},
                                   {cgcosim::wire::Fields::kPressureGradientFieldNumber, dp}};
      s.send(a, arrays);
    }
  }
}

/// An endpoint for the coupler to bind: a fresh ipc path per benchmark run (the previous
/// run's may linger), or a tcp port the system picks.
std::string bench_endpoint(const char* transport) {
  static int run = 0;
  if (std::string(transport) != "ipc") return "tcp://127.0.0.1:*";
  return "ipc:///tmp/cgc-bench-" + std::to_string(getpid()) + "-" + std::to_string(run++) + ".sock";
}

Envelope await(CouplerSocket& c) {
  Incoming in = c.receive(Millis(30000));
  if (in.kind != Incoming::Kind::kMessage)
    throw std::runtime_error("bench: no answer (" + std::to_string(static_cast<int>(in.kind)) + " " + in.detail + ")");
  return in.envelope;
}

// `serial`: the fluid's round trip, then the DEM's (the serial scheme); otherwise both
// services are sent their data at once and the two answers awaited together (the
// parallel scheme).
void exchange(benchmark::State& state, const char* transport, bool serial) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const std::string endpoint = bench_endpoint(transport);
  CouplerSocket coupler(endpoint);
  std::thread dem(serve, coupler.endpoint(), "dem", n), fluid(serve, coupler.endpoint(), "fluid", n);
  await(coupler);
  await(coupler);
  const std::vector<Vec3> force(n, Vec3{0.0, 1e-4, 0.0}), us(kCells);
  const std::vector<double> eps(kCells, 0.4), beta(kCells, 3e4);
  long long tick = 0;
  for (auto _ : state) {
    Envelope x;
    x.mutable_exchange();
    const ArrayField exchange_arrays[] = {{cgcosim::wire::Exchange::kPorosityFieldNumber, eps},
                                          {cgcosim::wire::Exchange::kSolidVelocityFieldNumber, us},
                                          {cgcosim::wire::Exchange::kBetaFieldNumber, beta}};
    coupler.send("fluid", x, exchange_arrays);
    Envelope a;
    a.mutable_advance()->set_until_tick(++tick);
    coupler.send("fluid", a);
    auto take = [&](const Envelope& e) {
      if (e.has_fields()) {
        benchmark::DoNotOptimize(get_vec3(e.fields().velocity(), kCells, "velocity"));
      } else {
        benchmark::DoNotOptimize(get_vec3(e.state().position(), n, "position"));
        benchmark::DoNotOptimize(get_vec3(e.state().velocity(), n, "velocity"));
      }
    };
    if (serial) take(await(coupler));
    Envelope f;
    f.mutable_forces();
    const ArrayField force_array[] = {{cgcosim::wire::Forces::kForceFieldNumber, force}};
    coupler.send("dem", f, force_array);
    coupler.send("dem", a);
    take(await(coupler));
    if (!serial) take(await(coupler));
  }
  state.counters["MB_per_exchange"] = static_cast<double>(coupler.stats().bytes_sent + coupler.stats().bytes_received) /
                                      static_cast<double>(state.iterations() + 1) / 1e6;
  Envelope stop;
  stop.mutable_shutdown();
  coupler.send("dem", stop);
  coupler.send("fluid", stop);
  dem.join();
  fluid.join();
}

// The floor under full_exchange: one Advance out and an empty State back, no arrays.
void round_trip(benchmark::State& state, const char* transport) {
  const std::string endpoint = bench_endpoint(transport);
  CouplerSocket coupler(endpoint);
  std::thread dem(serve, coupler.endpoint(), "dem", 0);
  await(coupler);
  long long tick = 0;
  for (auto _ : state) {
    Envelope a;
    a.mutable_advance()->set_until_tick(++tick);
    coupler.send("dem", a);
    benchmark::DoNotOptimize(await(coupler));
  }
  Envelope stop;
  stop.mutable_shutdown();
  coupler.send("dem", stop);
  dem.join();
}

BENCHMARK_CAPTURE(round_trip, ipc, "ipc")->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(round_trip, tcp, "tcp")->Unit(benchmark::kMicrosecond)->UseRealTime();
void full_exchange(benchmark::State& state, const char* transport) { exchange(state, transport, true); }
void parallel_exchange(benchmark::State& state, const char* transport) { exchange(state, transport, false); }

BENCHMARK_CAPTURE(full_exchange, ipc, "ipc")->Arg(10374)->Arg(35640)->Arg(291914)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(full_exchange, tcp, "tcp")->Arg(10374)->Arg(35640)->Arg(291914)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(parallel_exchange, ipc, "ipc")->Arg(10374)->Arg(35640)->Arg(291914)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  // As every cgcosim process does; CGC_DEFAULT_HEAP=1 measures without it.
  if (getenv("CGC_DEFAULT_HEAP") == nullptr) keep_large_blocks_in_heap();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
}

namespace {
// The coupler's share without sockets: pack, serialise, parse and unpack one State.
void state_codec(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const std::vector<Vec3> x(n, Vec3{0.05, 0.1, 0.05});
  for (auto _ : state) {
    Envelope e;
    put(x, e.mutable_state()->mutable_position());
    put(x, e.mutable_state()->mutable_velocity());
    std::string bytes = e.SerializeAsString();
    Envelope back;
    back.ParseFromString(bytes);
    benchmark::DoNotOptimize(get_vec3(back.state().position(), n, "position"));
    benchmark::DoNotOptimize(get_vec3(back.state().velocity(), n, "velocity"));
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n) * 48);
}
BENCHMARK(state_codec)->Arg(10374)->Arg(291914)->Unit(benchmark::kMillisecond);
}  // namespace
