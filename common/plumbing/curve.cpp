#include "plumbing/curve.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>

#include <cctype>
#include <fstream>
#include <sstream>
#include <utility>
#include <zmq.hpp>

#include "core/error.hpp"

namespace cgc::plumbing {
namespace {

constexpr const char* kMakeKeys =
    "make key pairs with `scripts/keys DIR` and give every process `--keys DIR` "
    "(docs/PROTOCOL.md, Security)";

/// The Z85 key in `path`, whitespace stripped; "" when the file does not exist.
std::string read_key_file(const std::string& path, const std::string& option) {
  std::ifstream in(path);
  if (!in) return "";
  std::stringstream ss;
  ss << in.rdbuf();
  std::string key;
  for (char c : ss.str())
    if (!std::isspace(static_cast<unsigned char>(c))) key += c;
  std::uint8_t binary[32];
  if (key.size() != 40 || zmq_z85_decode(binary, key.c_str()) == nullptr)
    throw InputError(option, "'" + path + "' does not hold a CURVE key (40 characters of Z85); " + kMakeKeys);
  return key;
}

std::string public_of(const std::string& secret) {
  char pub[41] = {};
  if (zmq_curve_public(pub, secret.c_str()) != 0)
    throw RunError(std::string("cannot derive a CURVE public key: ") + zmq_strerror(zmq_errno()));
  return pub;
}

/// The host of a tcp:// endpoint ("" for other transports), without a source part
/// (`tcp://SRC;HOST:PORT`) or IPv6 brackets.
std::string tcp_host(const std::string& endpoint) {
  if (endpoint.rfind("tcp://", 0) != 0) return "";
  std::string rest = endpoint.substr(6);
  if (const auto semi = rest.find(';'); semi != std::string::npos) rest = rest.substr(semi + 1);
  const auto colon = rest.rfind(':');
  std::string host = colon == std::string::npos ? rest : rest.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  return host;
}

bool loopback_address(const sockaddr* a) {
  if (a->sa_family == AF_INET)
    return (ntohl(reinterpret_cast<const sockaddr_in*>(a)->sin_addr.s_addr) >> 24) == 127;
  if (a->sa_family == AF_INET6) {
    const in6_addr& v6 = reinterpret_cast<const sockaddr_in6*>(a)->sin6_addr;
    if (IN6_IS_ADDR_LOOPBACK(&v6)) return true;
    return IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127;
  }
  return false;
}

}  // namespace

bool is_loopback_host(const std::string& host) {
  if (host == "lo" || host == "localhost") return true;
  if (host.empty() || host == "*") return false;
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0 || found == nullptr) return false;
  bool all = true;
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) all = all && loopback_address(a->ai_addr);
  freeaddrinfo(found);
  return all;
}

CurveKeys read_keys(const std::string& dir, const std::string& role, const std::string& option) {
  if (!zmq_has("curve"))
    throw RunError("this libzmq was built without CURVE (zmq_has(\"curve\") is false); it cannot use --keys");
  auto required = [&](const std::string& name) {
    const std::string path = dir + "/" + name;
    std::string key = read_key_file(path, option);
    if (key.empty()) throw InputError(option, "'" + path + "' is missing; " + kMakeKeys);
    return key;
  };
  CurveKeys k;
  k.secret_key = required(role + ".key");
  k.public_key = public_of(k.secret_key);
  if (role == "coupler") {
    for (const char* client : {"dem", "fluid"}) {
      std::string key = read_key_file(dir + "/" + client + ".pub", option);
      if (!key.empty()) k.clients[client] = key;
    }
    if (k.clients.empty())
      throw InputError(option, "'" + dir + "' holds neither dem.pub nor fluid.pub: the coupler would admit no service; " +
                                   kMakeKeys);
  } else {
    k.server_key = required("coupler.pub");
  }
  return k;
}

std::string loopback_by_default(const std::string& endpoint) {
  if (endpoint.rfind("tcp://:", 0) == 0) return "tcp://127.0.0.1:" + endpoint.substr(7);
  return endpoint;
}

bool is_network_endpoint(const std::string& endpoint) {
  return endpoint.rfind("tcp://", 0) == 0 && !is_loopback_host(tcp_host(endpoint));
}

void require_keys_off_loopback(const std::string& endpoint, const CurveKeys& keys, const std::string& option) {
  if (keys.enabled() || !is_network_endpoint(endpoint)) return;
  throw InputError(option, "'" + endpoint +
                               "' is not a loopback address, and plaintext tcp is allowed on loopback only: " +
                               kMakeKeys);
}

// ---------------------------------------------------------------- ZAP

ZapHandler::ZapHandler(zmq::context_t& context, const std::map<std::string, std::string>& clients) {
  for (const auto& [role, key] : clients) {
    role_of_key_[key] = role;
    known_ += (known_.empty() ? "" : ", ") + role;
  }
  socket_ = std::make_unique<zmq::socket_t>(context, zmq::socket_type::rep);
  socket_->set(zmq::sockopt::linger, 0);
  try {
    socket_->bind("inproc://zeromq.zap.01");
  } catch (const zmq::error_t& e) {
    throw RunError(std::string("cannot start the CURVE authenticator (one per process): ") + e.what());
  }
  thread_ = std::thread([this] { serve(); });
}

ZapHandler::~ZapHandler() {
  stop_ = true;
  thread_.join();
}

std::vector<std::string> ZapHandler::take_refusals() {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(refusals_, {});
}

void ZapHandler::serve() {
  while (!stop_) {
    zmq::pollitem_t item{socket_->handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(100));
    if (!(item.revents & ZMQ_POLLIN)) continue;
    // version, request id, domain, address, routing id, mechanism, credentials...
    std::vector<std::string> frames;
    zmq::message_t part;
    do {
      (void)socket_->recv(part);
      frames.push_back(part.to_string());
    } while (part.more());
    const std::string request_id = frames.size() > 1 ? frames[1] : "";
    std::string status = "400", text = "not a CURVE client", user;
    const std::string address = frames.size() > 3 ? frames[3] : "?";
    if (frames.size() >= 7 && frames[5] == "CURVE" && frames[6].size() == 32) {
      char key[41] = {};
      zmq_z85_encode(key, reinterpret_cast<const std::uint8_t*>(frames[6].data()), 32);
      if (auto it = role_of_key_.find(key); it != role_of_key_.end()) {
        status = "200";
        text = "OK";
        user = it->second;
      } else {
        text = "unknown public key";
        std::lock_guard<std::mutex> lock(mutex_);
        refusals_.push_back("a client at " + address + " with the public key " + key +
                            ", not one of the keys given (" + known_ + ")");
      }
    } else {
      std::lock_guard<std::mutex> lock(mutex_);
      refusals_.push_back("a client at " + address + " without CURVE (mechanism " +
                          (frames.size() > 5 ? frames[5] : "?") + ")");
    }
    const std::string reply[] = {"1.0", request_id, status, text, user, ""};
    for (std::size_t i = 0; i < 6; ++i)
      socket_->send(zmq::buffer(reply[i]), i + 1 < 6 ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }
}

}  // namespace cgc::plumbing
