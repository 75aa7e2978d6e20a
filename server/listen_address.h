// The addresses fringe-server listens on (--listen, --http-listen), checked
// at start so that a typo fails there and then: "host:port", "[v6]:port", a
// port alone (loopback), or, for gRPC only, "unix:PATH". Port 0 asks the
// system for a free one.
#pragma once

#include <string>

#include "fringe/base/status.h"

namespace fringe::server {

struct ListenAddress {
  std::string host;  // without IPv6 brackets; the path for a unix socket
  int port = 0;      // 0..65535
  bool unix_socket = false;
  // gRPC's form: "host:port", "[v6]:port" or "unix:PATH".
  std::string ToString() const;
};

// INVALID_ARGUMENT naming `flag` for anything but the forms above: a missing
// or empty host, a port with anything but digits, a port past 65535.
StatusOr<ListenAddress> ParseListenAddress(const std::string& flag, const std::string& text,
                                           bool allow_unix);

// Why a server could not listen on `address`: UNAVAILABLE naming `flag`,
// with the system's reason ("Address already in use") found by binding a
// socket of our own that shares nothing (no SO_REUSEPORT). Called after the
// server's own bind failed; where the probe binds, the reason stays general.
Status ExplainBindFailure(const std::string& flag, const ListenAddress& address);

}  // namespace fringe::server
