#pragma once
// Security of the transport (docs/PROTOCOL.md, Security): ZeroMQ CURVE keys, the ZAP
// handler with which the coupler admits only the services whose public keys it was given,
// and the rule that plaintext tcp is allowed on loopback only. scripts/keys makes the key
// files this reads.
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace zmq {
class context_t;
class socket_t;
}  // namespace zmq

namespace cgc::plumbing {

/// The CURVE keys of one end, as Z85 text (40 characters each). Empty: no CURVE.
struct CurveKeys {
  std::string public_key, secret_key;
  std::string server_key;                      ///< a service's: the coupler's public key
  std::map<std::string, std::string> clients;  ///< the coupler's: role -> public key it admits
  bool enabled() const { return !secret_key.empty(); }
};

/// Reads the keys of `role` from `dir` (the files of scripts/keys): for "coupler",
/// coupler.key and the public keys dem.pub and fluid.pub of the services it admits (at
/// least one); for a service, ROLE.key and coupler.pub. A .key file holds the secret key;
/// the public key is derived from it. Throws InputError naming `option` for a missing or
/// malformed file, RunError when this libzmq has no CURVE.
CurveKeys read_keys(const std::string& dir, const std::string& role, const std::string& option = "--keys");

/// `tcp://:PORT` (no host) as `tcp://127.0.0.1:PORT`; any other endpoint unchanged. tcp
/// binds to loopback unless the endpoint names another address.
std::string loopback_by_default(const std::string& endpoint);

/// True when every address `host` names (an IP address, a name, "lo") is a loopback one.
bool is_loopback_host(const std::string& host);

/// True for a tcp:// endpoint whose host is not a loopback address (`*`, 0.0.0.0, a
/// network address, a name that resolves to one).
bool is_network_endpoint(const std::string& endpoint);

/// Refuses (InputError naming `option`) plaintext tcp on a non-loopback address: without
/// keys, only ipc://, inproc:// and loopback tcp are allowed. The message says how to make
/// keys.
void require_keys_off_loopback(const std::string& endpoint, const CurveKeys& keys, const std::string& option);

/// The ZAP handler (RFC 27) of the coupler's socket: admits a CURVE client whose public key
/// is one of `clients` and gives it that role as its User-Id; refuses any other, keeping a
/// line naming its address and key. One per process at a time (ZAP has one fixed inproc
/// endpoint per context); it must exist before the socket binds.
class ZapHandler {
 public:
  ZapHandler(zmq::context_t& context, const std::map<std::string, std::string>& clients);
  ~ZapHandler();
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

  /// The refusals since the last call, oldest first, e.g. "a client at 10.0.0.2 with the
  /// public key Xy..., not one of the keys given (dem, fluid)".
  std::vector<std::string> take_refusals();

 private:
  void serve();
  std::unique_ptr<zmq::socket_t> socket_;
  std::map<std::string, std::string> role_of_key_;  ///< public key -> role
  std::string known_;                               ///< "dem, fluid", for messages
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<std::string> refusals_;
  std::thread thread_;
};

}  // namespace cgc::plumbing
