#include "auth.h"

#include <openssl/crypto.h>
#include <openssl/sha.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>

namespace fringe::server {
namespace {

constexpr std::size_t kMinTokenLength = 16;

std::string Digest(std::string_view s) {
  std::string d(SHA256_DIGEST_LENGTH, '\0');
  SHA256(reinterpret_cast<const unsigned char*>(s.data()), s.size(),
         reinterpret_cast<unsigned char*>(d.data()));
  return d;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

}  // namespace

StatusOr<TokenSet> TokenSet::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    const int e = errno;
    const std::string why = std::strerror(e);
    return Status(e == ENOENT ? StatusCode::kNotFound : StatusCode::kPermissionDenied,
                  "--auth-token-file " + path + ": " + why);
  }
  std::vector<std::string> tokens;
  for (std::string line; std::getline(in, line);) {
    line = Trim(line);
    if (line.empty() || line[0] == '#') continue;
    if (line.size() < kMinTokenLength) {
      return InvalidArgumentError("--auth-token-file " + path + ": a token must be at least " +
                                  std::to_string(kMinTokenLength) + " characters, got " +
                                  std::to_string(line.size()));
    }
    tokens.push_back(line);
  }
  if (tokens.empty()) {
    return InvalidArgumentError("--auth-token-file " + path + " holds no token");
  }
  return Of(tokens);
}

TokenSet TokenSet::Of(const std::vector<std::string>& tokens) {
  TokenSet t;
  for (const std::string& token : tokens) t.digests_.push_back(Digest(token));
  return t;
}

bool TokenSet::Accepts(std::string_view token) const {
  const std::string d = Digest(token);
  int matches = 0;
  for (const std::string& known : digests_) {
    matches |= CRYPTO_memcmp(known.data(), d.data(), d.size()) == 0;
  }
  return matches != 0;
}

Status TokenSet::Check(std::string_view authorization) const {
  if (!enabled()) return OkStatus();
  constexpr std::string_view kScheme = "bearer ";
  if (authorization.empty()) {
    return Status(StatusCode::kUnauthenticated,
                  "this server needs a bearer token: send 'authorization: Bearer <token>'");
  }
  const bool bearer =
      authorization.size() > kScheme.size() &&
      std::equal(kScheme.begin(), kScheme.end(), authorization.begin(),
                 [](char a, char b) { return a == std::tolower(static_cast<unsigned char>(b)); });
  if (!bearer) {
    return Status(StatusCode::kUnauthenticated,
                  "the authorization is not a bearer token: send 'authorization: Bearer <token>'");
  }
  if (!Accepts(authorization.substr(kScheme.size()))) {
    return Status(StatusCode::kUnauthenticated, "the bearer token is not accepted");
  }
  return OkStatus();
}

bool IsLoopback(const std::string& address) {
  return address.rfind("127.", 0) == 0 || address.rfind("localhost:", 0) == 0 ||
         address.rfind("[::1]:", 0) == 0 || address.rfind("unix:", 0) == 0;
}

Status CheckExposure(const std::string& flag, const std::string& address, bool tls, bool tokens,
                     bool allow_insecure_remote) {
  if (address.empty() || IsLoopback(address) || tls || tokens || allow_insecure_remote) {
    return OkStatus();
  }
  return InvalidArgumentError(flag + " " + address +
                              " is not a loopback address: serve the network with --tls-cert/"
                              "--tls-key or --auth-token-file, or pass --allow-remote to do it "
                              "without either");
}

}  // namespace fringe::server
