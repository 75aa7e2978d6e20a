// Whether an HTTP client has gone while its unary call is worked on.
// Debian's cpp-httplib (0.11) gives a handler the request's addresses but
// not its socket, and has no is_connection_closed(): the socket is found
// among this process's descriptors by its two addresses (unique while the
// handler runs, since httplib closes it only after), and polled for the
// peer's hang-up (POLLRDHUP: its FIN, also through TLS). A client that
// shuts down its sending side after the request (a half-close, as `nc -N`
// does) counts as gone: HTTP clients and browsers do not.
#pragma once

#include <mutex>
#include <string>

namespace fringe::server {

class PeerSocket {
 public:
  // The connection from remote_addr:remote_port (httplib's numeric host:
  // "127.0.0.1", "::1", "::ffff:127.0.0.1", "fe80::1%lo") to local_port.
  PeerSocket(std::string remote_addr, int remote_port, int local_port)
      : remote_addr_(std::move(remote_addr)), remote_port_(remote_port), local_port_(local_port) {}

  // True once the peer has closed or reset its side. Finds the socket on the
  // first call (safe from several threads); one not found (a unix socket)
  // is never called gone.
  bool Gone();

 private:
  std::string remote_addr_;
  int remote_port_, local_port_;
  std::once_flag found_;
  int fd_ = -1;  // set once, under found_
};

}  // namespace fringe::server
