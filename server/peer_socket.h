// Whether an HTTP client has gone while its unary call is worked on.
// Debian's cpp-httplib (0.11) gives a handler the request's addresses but
// not its socket, and has no is_connection_closed(): the socket is found
// among this process's descriptors by its two addresses (unique while the
// handler runs, since httplib closes it only after), and polled for the
// peer's hang-up (POLLRDHUP: a FIN, even with a TLS close_notify before it).
#pragma once

#include <string>

namespace fringe::server {

class PeerSocket {
 public:
  // The connection from remote_addr:remote_port to this process's local_port.
  PeerSocket(std::string remote_addr, int remote_port, int local_port)
      : remote_addr_(std::move(remote_addr)), remote_port_(remote_port), local_port_(local_port) {}

  // True once the peer has closed or reset its side. Finds the socket on the
  // first call; one not found (a unix socket, an address httplib spelled
  // otherwise) is never called gone.
  bool Gone();

 private:
  std::string remote_addr_;
  int remote_port_, local_port_;
  int fd_ = -2;  // -2: not looked for yet; -1: not found
};

}  // namespace fringe::server
