// PeerSocket finds a connection by its addresses, however httplib spells
// the client's (a dual-stack listener's "::ffff:127.0.0.1" included), and
// says the client has gone once it closes.
#include "peer_socket.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>

namespace fringe {
namespace {

int Port(int fd, bool peer) {
  sockaddr_storage a{};
  socklen_t n = sizeof a;
  (peer ? getpeername : getsockname)(fd, reinterpret_cast<sockaddr*>(&a), &n);
  return a.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6&>(a).sin6_port)
                                 : ntohs(reinterpret_cast<sockaddr_in&>(a).sin_port);
}

TEST(PeerSocket, FindsADualStackConnectionAndSeesItsClientLeave) {
  // A dual-stack listener on [::], as httplib makes one (IPV6_V6ONLY off).
  const int listener = socket(AF_INET6, SOCK_STREAM, 0);
  ASSERT_GE(listener, 0);
  const int no = 0;
  setsockopt(listener, IPPROTO_IPV6, IPV6_V6ONLY, &no, sizeof no);
  sockaddr_in6 any{};
  any.sin6_family = AF_INET6;
  any.sin6_addr = in6addr_any;
  ASSERT_EQ(bind(listener, reinterpret_cast<sockaddr*>(&any), sizeof any), 0);
  ASSERT_EQ(listen(listener, 4), 0);
  const int server_port = Port(listener, false);
  for (const char* spelling : {"::ffff:127.0.0.1", "127.0.0.1"}) {
    const int client = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(server_port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(connect(client, reinterpret_cast<sockaddr*>(&to), sizeof to), 0);
    const int accepted = accept(listener, nullptr, nullptr);
    ASSERT_GE(accepted, 0);
    server::PeerSocket peer(spelling, Port(client, false), server_port);
    server::PeerSocket stranger(spelling, Port(client, false) ^ 1, server_port);
    EXPECT_FALSE(peer.Gone()) << spelling;
    close(client);
    bool gone = false;
    for (int i = 0; i < 200 && !gone; ++i) {
      gone = peer.Gone();
      if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_TRUE(gone) << spelling << ": the client's close was not seen";
    EXPECT_FALSE(stranger.Gone());  // another port: not this connection, never called gone
    close(accepted);
  }
  close(listener);
}

}  // namespace
}  // namespace fringe
