// Access control: bearer tokens (--auth-token-file) checked the same way on
// gRPC and HTTP, and the rule for which addresses a server may listen on.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fringe/base/status.h"

namespace fringe::server {

// The accepted tokens. Only SHA-256 digests are kept; a presented token is
// hashed and compared with every digest by CRYPTO_memcmp (constant time, no
// early exit across tokens), so timing tells nothing of a token's prefix.
class TokenSet {
 public:
  TokenSet() = default;  // empty: no authentication
  // One token per line; blank lines and lines starting with # are skipped.
  // Errors: NOT_FOUND / PERMISSION_DENIED reading the file, INVALID_ARGUMENT
  // for a file with no token or a token shorter than 16 characters.
  static StatusOr<TokenSet> Load(const std::string& path);
  static TokenSet Of(const std::vector<std::string>& tokens);

  bool enabled() const { return !digests_.empty(); }
  bool Accepts(std::string_view token) const;
  // OK when no tokens are configured or `authorization` ("Bearer <token>",
  // the scheme case-insensitive) carries an accepted one; else
  // UNAUTHENTICATED saying what was missing.
  Status Check(std::string_view authorization) const;

 private:
  std::vector<std::string> digests_;  // 32 bytes each
};

// Loopback addresses (127.x, localhost, [::1], unix sockets).
bool IsLoopback(const std::string& address);

// A non-loopback `address` needs TLS or tokens, or `allow_insecure_remote`
// (--allow-remote); INVALID_ARGUMENT naming `flag` otherwise.
Status CheckExposure(const std::string& flag, const std::string& address, bool tls, bool tokens,
                     bool allow_insecure_remote);

}  // namespace fringe::server
