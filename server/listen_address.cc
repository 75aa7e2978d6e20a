#include "listen_address.h"

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace fringe::server {
namespace {

Status Malformed(const std::string& flag, const std::string& text, const std::string& why) {
  return InvalidArgumentError(flag +
                              " must be host:port, [v6]:port or a port alone (0..65535), got '" +
                              text + "': " + why);
}

}  // namespace

std::string ListenAddress::ToString() const {
  if (unix_socket) return "unix:" + host;
  const bool v6 = host.find(':') != std::string::npos;
  return (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

StatusOr<ListenAddress> ParseListenAddress(const std::string& flag, const std::string& text,
                                           bool allow_unix) {
  ListenAddress out;
  if (text.rfind("unix:", 0) == 0) {
    if (!allow_unix) return Malformed(flag, text, "unix sockets are for --listen only");
    out.unix_socket = true;
    out.host = text.substr(5);
    if (out.host.empty()) return Malformed(flag, text, "unix: needs a path");
    return out;
  }
  std::string port = text;
  const std::size_t colon = text.rfind(':');
  if (colon != std::string::npos) {
    out.host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (out.host.size() >= 2 && out.host.front() == '[' && out.host.back() == ']') {
      out.host = out.host.substr(1, out.host.size() - 2);
    } else if (out.host.find_first_of(":[]") != std::string::npos) {
      return Malformed(flag, text, "an IPv6 host goes in brackets");
    }
    if (out.host.empty()) return Malformed(flag, text, "the host is empty");
    if (out.host.find_first_of(" \t/") != std::string::npos) {
      return Malformed(flag, text, "the host has a space or a slash");
    }
  } else {
    out.host = "127.0.0.1";  // a port alone: loopback
  }
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos) {
    return Malformed(flag, text, "the port must be digits only");
  }
  out.port = std::stoi(port);
  if (out.port > 65535) return Malformed(flag, text, "the port is past 65535");
  return out;
}

Status ExplainBindFailure(const std::string& flag, const ListenAddress& address) {
  const std::string where = flag + " " + address.ToString();
  if (address.unix_socket) return UnavailableError(where + ": cannot listen on the unix socket");
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(address.port);
  if (const int rc = getaddrinfo(address.host.c_str(), port.c_str(), &hints, &found); rc != 0) {
    return UnavailableError(where + ": cannot resolve the host: " + gai_strerror(rc));
  }
  std::string reason = "cannot listen there";
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    const int yes = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);  // TIME_WAIT is no conflict
    const bool bound = bind(fd, a->ai_addr, a->ai_addrlen) == 0;
    const int err = errno;
    close(fd);
    if (!bound) {
      reason = std::strerror(err);
      if (err == EADDRINUSE) reason += " (another server, or another fringe-server, holds it)";
      break;
    }
  }
  freeaddrinfo(found);
  return UnavailableError(where + ": " + reason);
}

}  // namespace fringe::server
