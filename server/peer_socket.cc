#include "peer_socket.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <optional>

namespace fringe::server {
namespace {

// An address as 16 bytes, IPv4 as its v4-mapped IPv6 form, so that a
// dual-stack socket's "::ffff:127.0.0.1" and "127.0.0.1" compare equal.
using Address = std::array<unsigned char, 16>;

Address Mapped(const in_addr& v4) {
  Address a{};
  a[10] = a[11] = 0xff;
  std::memcpy(a.data() + 12, &v4, 4);
  return a;
}

std::optional<Address> Parse(std::string text) {
  text = text.substr(0, text.find('%'));  // a link-local address's scope
  in_addr v4{};
  if (inet_pton(AF_INET, text.c_str(), &v4) == 1) return Mapped(v4);
  in6_addr v6{};
  if (inet_pton(AF_INET6, text.c_str(), &v6) == 1) {
    Address a;
    std::memcpy(a.data(), &v6, 16);
    return a;
  }
  return std::nullopt;
}

bool AddressPort(const sockaddr_storage& s, Address* address, int* port) {
  if (s.ss_family == AF_INET) {
    const auto& v4 = reinterpret_cast<const sockaddr_in&>(s);
    *address = Mapped(v4.sin_addr);
    *port = ntohs(v4.sin_port);
    return true;
  }
  if (s.ss_family == AF_INET6) {
    const auto& v6 = reinterpret_cast<const sockaddr_in6&>(s);
    std::memcpy(address->data(), &v6.sin6_addr, 16);
    *port = ntohs(v6.sin6_port);
    return true;
  }
  return false;
}

int Find(const std::string& remote_addr, int remote_port, int local_port) {
  const std::optional<Address> remote = Parse(remote_addr);
  if (!remote) return -1;
  DIR* dir = opendir("/proc/self/fd");
  if (dir == nullptr) return -1;
  int found = -1;
  while (const dirent* e = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0' || fd == dirfd(dir)) continue;
    sockaddr_storage local{}, peer{};
    socklen_t ln = sizeof local, pn = sizeof peer;
    if (getsockname(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&local), &ln) != 0) continue;
    if (getpeername(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&peer), &pn) != 0) continue;
    Address la{}, pa{};
    int lp = 0, pp = 0;
    if (!AddressPort(local, &la, &lp) || !AddressPort(peer, &pa, &pp)) continue;
    if (lp == local_port && pp == remote_port && pa == *remote) {
      found = static_cast<int>(fd);
      break;
    }
  }
  closedir(dir);
  return found;
}

}  // namespace

bool PeerSocket::Gone() {
  std::call_once(found_, [this] { fd_ = Find(remote_addr_, remote_port_, local_port_); });
  if (fd_ < 0) return false;
  pollfd p{fd_, POLLRDHUP, 0};
  if (poll(&p, 1, 0) <= 0) return false;
  return (p.revents & (POLLRDHUP | POLLHUP | POLLERR)) != 0;
}

}  // namespace fringe::server
