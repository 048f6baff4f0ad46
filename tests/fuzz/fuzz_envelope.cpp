// Fuzz target: any bytes as a message from a service. They arrive through the coupler's
// own socket (CouplerSocket over inproc://, from a DEALER named "dem"), are decoded and
// checked as every received message is (protocol version, sequence), and a decoded body
// goes through the decoders the coupler applies to it: the State, Fields and DemStep
// readers of link_messages (sizes, finiteness, ascending ids) and the plumbing array
// readers. Refusals are RunError or InputError; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <zmq.hpp>

#include "app/link_messages.hpp"
#include "core/error.hpp"
#include "plumbing/arrays.hpp"
#include "plumbing/transport.hpp"

namespace {

using namespace cgc;
using plumbing::Incoming;

struct Link {
  plumbing::CouplerSocket coupler{"inproc://fuzz-envelope"};
  zmq::socket_t dem{plumbing::context(), zmq::socket_type::dealer};
  Link() {
    dem.set(zmq::sockopt::routing_id, "dem");
    dem.set(zmq::sockopt::linger, 0);
    dem.connect(coupler.endpoint());
  }
};

/// The coupler's readers of a decoded body, at the sizes the body claims and one more.
void read_body(const plumbing::Envelope& e) {
  const std::string who = "fuzz";
  for (std::size_t extra : {std::size_t{0}, std::size_t{1}}) {
    try {
      if (e.has_state()) {
        coupler::DemState into;
        const auto n = static_cast<std::size_t>(e.state().radius_size()) + extra;
        coupler::messages::take_state(e.state(), n, true, who, into);  // a full State first
        coupler::messages::take_state(e.state(), n, false, who, into);  // then as a later one
        if (e.state().has_step()) coupler::messages::take_step(e.state().step(), 1e-3, who);
      } else if (e.has_fields()) {
        coupler::GasState into;
        coupler::messages::take_fields(e.fields(), static_cast<std::size_t>(e.fields().pressure_size()) + extra, who,
                                       into);
      } else if (e.has_forces()) {
        const auto n = static_cast<std::size_t>(e.forces().beta_size()) + extra;
        (void)plumbing::get_vec3(e.forces().force(), n, "Forces.force");
        (void)plumbing::get_scalars(e.forces().beta(), n, "Forces.beta");
      } else if (e.has_exchange()) {
        std::vector<double> out;
        plumbing::read_scalars(e.exchange().porosity(), static_cast<std::size_t>(e.exchange().porosity_size()) + extra,
                               "Exchange.porosity", out, {0.0, 1.0, true});
      }
    } catch (const RunError&) {
    } catch (const InputError&) {
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Link link;
  link.coupler.forget("dem");  // each input is the peer's first message: sequence 1
  link.dem.send(zmq::const_buffer(data, size));
  const Incoming in = link.coupler.receive(plumbing::Millis(1000));
  if (in.kind == Incoming::Kind::kTimeout) __builtin_trap();  // a sent message must arrive
  if (in.kind == Incoming::Kind::kMessage) read_body(in.envelope);
  return 0;
}
