#include "channel.h"

#include <netdb.h>
#include <sys/socket.h>

#include <fstream>
#include <sstream>

namespace fringe::client {
namespace {

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, sep);) {
    const auto b = part.find_first_not_of(' '), e = part.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? "" : part.substr(b, e - b + 1));
  }
  if (s.empty() || s.back() == sep) out.push_back("");  // getline drops a trailing empty field
  return out;
}

// host:port or [v6]:port into its parts.
bool HostPort(const std::string& address, std::string* host, std::string* port) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos || colon + 1 == address.size()) return false;
  *host = address.substr(0, colon);
  *port = address.substr(colon + 1);
  if (host->size() >= 2 && host->front() == '[' && host->back() == ']') {
    *host = host->substr(1, host->size() - 2);
  }
  return !host->empty();
}

}  // namespace

StatusOr<std::string> TargetFor(const std::string& servers) {
  const std::vector<std::string> parts = Split(servers, ',');
  if (parts.size() == 1 && !parts[0].empty()) return parts[0];  // gRPC resolves it (dns)
  std::vector<std::string> v4, v6;
  for (const std::string& p : parts) {
    std::string host, port;
    if (!HostPort(p, &host, &port)) {
      return InvalidArgumentError("--server must be HOST:PORT[,HOST:PORT...], got '" + servers +
                                  "'");
    }
    addrinfo hints{};
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* found = nullptr;
    if (getaddrinfo(host.c_str(), port.c_str(), &hints, &found) != 0 || found == nullptr) {
      return Status(StatusCode::kUnavailable, "cannot resolve " + p);
    }
    char name[NI_MAXHOST];
    const bool six = found->ai_family == AF_INET6;
    getnameinfo(found->ai_addr, found->ai_addrlen, name, sizeof name, nullptr, 0, NI_NUMERICHOST);
    freeaddrinfo(found);
    // (Appended piecewise: GCC 12's -Wrestrict misfires on "[" + name + ...)
    std::string entry;
    if (six) entry += '[';
    entry += name;
    if (six) entry += ']';
    entry += ':';
    entry += port;
    (six ? v6 : v4).push_back(std::move(entry));
  }
  if (!v4.empty() && !v6.empty()) {
    return InvalidArgumentError("--server mixes IPv4 and IPv6 replicas: use one family");
  }
  std::string target = v4.empty() ? "ipv6:" : "ipv4:";
  const auto& list = v4.empty() ? v6 : v4;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (i) target += ',';
    target += list[i];
  }
  return target;
}

std::string ServiceConfigJson(int max_attempts) {
  const int attempts = std::max(2, std::min(max_attempts, 5));  // gRPC caps retries at 5
  std::string json = R"({"loadBalancingConfig": [{"round_robin": {}}])";
  if (max_attempts > 1) {
    json += R"(, "methodConfig": [{"name": [{"service": "fringe.v1.Renderer"}],
        "retryPolicy": {"maxAttempts": )" +
            std::to_string(attempts) +
            R"(, "initialBackoff": "0.1s", "maxBackoff": "1s",
          "backoffMultiplier": 2, "retryableStatusCodes": ["UNAVAILABLE"]}}])";
  }
  return json + "}";
}

StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const ChannelConfig& config) {
  FRINGE_ASSIGN_OR_RETURN(const std::string target, TargetFor(config.servers));
  grpc::ChannelArguments args;
  args.SetServiceConfigJSON(ServiceConfigJson(config.max_attempts));
  args.SetInt(GRPC_ARG_ENABLE_RETRIES, config.max_attempts > 1 ? 1 : 0);
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (config.tls || !config.tls_ca.empty()) {
    grpc::SslCredentialsOptions ssl;
    if (!config.tls_ca.empty()) {
      std::ifstream in(config.tls_ca);
      std::stringstream pem;
      pem << in.rdbuf();
      if (!in || pem.str().empty()) {
        return InvalidArgumentError("--tls-ca " + config.tls_ca + " cannot be read");
      }
      ssl.pem_root_certs = pem.str();
    }
    if (!config.tls_server_name.empty()) {
      args.SetSslTargetNameOverride(config.tls_server_name);
    }
    credentials = grpc::SslCredentials(ssl);
  }
  return grpc::CreateCustomChannel(target, credentials, args);
}

void Authorize(const ChannelConfig& config, grpc::ClientContext* context) {
  if (!config.token.empty()) context->AddMetadata("authorization", "Bearer " + config.token);
}

}  // namespace fringe::client
