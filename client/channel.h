// How the fringe client reaches its servers: one address or several
// (comma-separated: replicas, balanced round-robin per call), plaintext or
// TLS, with an optional bearer token, and retries of UNAVAILABLE for every
// fringe.v1.Renderer method (all are idempotent: renders and cache reads are
// pure, and clearing twice clears once).
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>
#include <vector>

#include "fringe/base/status.h"

namespace fringe::client {

struct ChannelConfig {
  std::string servers;          // "host:port" or "host:port,host:port,..."
  bool tls = false;             // TLS with the system's roots, or with tls_ca
  std::string tls_ca;           // PEM file of the roots to trust (implies tls)
  std::string tls_server_name;  // override the name checked in the certificate
  std::string token;            // bearer token sent on every call
  int max_attempts = 4;         // per call, on UNAVAILABLE (1: no retry)
};

// The gRPC target for `servers`: the address itself for one, else an
// "ipv4:"/"ipv6:" list of resolved addresses. INVALID_ARGUMENT for an empty
// entry or one without a port; UNAVAILABLE when a name does not resolve.
StatusOr<std::string> TargetFor(const std::string& servers);

// The service config: round_robin over the addresses, and the retry policy.
std::string ServiceConfigJson(int max_attempts);

// Errors as TargetFor, and INVALID_ARGUMENT for an unreadable tls_ca.
StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const ChannelConfig& config);

// Adds the bearer token (if any) to a call.
void Authorize(const ChannelConfig& config, grpc::ClientContext* context);

}  // namespace fringe::client
