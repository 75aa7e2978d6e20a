// The WDF cache's shared tier in Redis (hiredis), behind memory and disk,
// for a lab's replicas: values are the disk tier's entries (the full key
// and a CRC-32 of the payload, checked on load), zlib-compressed, under
// "fringe:wdf:<content hash>" with a TTL; entries over max_entry_bytes are
// not stored. A SET NX lease ("fringe:lease:<hash>", expiring) lets one
// replica compute a WDF while the others wait for it to appear.
//
// Redis being down or slow never stops a render: every command has a
// timeout, a failure marks the tier down (logged once), and while down its
// calls return at once without touching the network; it reconnects by
// itself, at most once per reconnect interval, and logs when it is back.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "fringe/base/status.h"

struct redisContext;

namespace fringe::server {

struct RedisConfig {
  std::string url;                          // redis://[:password@]host:port[/db]
  int ttl_seconds = 7 * 24 * 3600;          // entries expire (0: never)
  long long max_entry_bytes = 256LL << 20;  // compressed; larger ones stay local
  int timeout_ms = 500;                     // connect and per command
  int lease_seconds = 120;                  // how long a computing replica holds its lease
  int reconnect_ms = 1000;                  // at most one reconnect attempt per interval
};

// redis://host:port/db parsed. INVALID_ARGUMENT naming --cache-redis.
struct RedisAddress {
  std::string host, password;
  int port = 6379, db = 0;
};
StatusOr<RedisAddress> ParseRedisUrl(const std::string& url);

class RedisTier {
 public:
  // Errors: INVALID_ARGUMENT for a bad URL. Connecting is lazy: a server
  // starts even while Redis is down.
  static StatusOr<std::unique_ptr<RedisTier>> Create(RedisConfig config);
  ~RedisTier();

  enum class Outcome { kHit, kMiss, kDown };
  Outcome Get(const std::string& hash, std::string* value);
  // False when down or refused (too large: then nothing is sent).
  bool Set(const std::string& hash, const std::string& value);
  // True when this caller now holds the lease for `hash` (or Redis is down:
  // then there is nobody to wait for).
  bool TryLease(const std::string& hash, const std::string& owner);
  void Release(const std::string& hash, const std::string& owner);
  // Deletes every fringe:wdf:* entry (ClearCache with disk).
  void Clear();

  bool up();
  std::int64_t errors() const;
  const RedisConfig& config() const { return config_; }

 private:
  RedisTier(RedisConfig config, RedisAddress address);
  redisContext* Connection();   // REQUIRES: mu_ held; null while down
  void Fail(const char* what);  // REQUIRES: mu_ held

  RedisConfig config_;
  RedisAddress address_;
  mutable std::mutex mu_;
  redisContext* context_ = nullptr;
  bool down_logged_ = false;
  std::chrono::steady_clock::time_point next_attempt_{};
  std::int64_t errors_ = 0;
};

// zlib around a value; Decompress: DATA_LOSS for a corrupt one.
std::string Compress(const std::string& raw);
StatusOr<std::string> Decompress(const std::string& packed);

}  // namespace fringe::server
