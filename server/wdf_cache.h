// The server's WDF cache: the core's PreparedWdfStore with two tiers.
//   memory  LRU bounded in bytes (--cache-bytes)
//   disk    content-addressed files under --cache-dir (disk_tier.h: written
//           to a temporary name and renamed, bounded by --cache-disk-bytes
//           and --cache-disk-ttl-seconds, off when the folder cannot be
//           written), each holding its full key and a CRC-32 of its payload,
//           verified on load: a corrupt or truncated file is logged, counted,
//           removed and recomputed, never served. It survives a restart.
//   redis   shared between replicas (--cache-redis, redis_tier.h): the disk
//           tier's entries, compressed, with a TTL; a SET NX lease keeps
//           replicas from computing the same WDF twice. Down or slow, it is
//           skipped (and says so), never waited on past its timeouts.
// Identical concurrent requests compute once (single flight): the others
// wait for the first and report the tier "shared". Other prepared objects
// (PreparedWdfStore::GetOrComputeObject) go the same way.
#pragma once

#include <cstdint>
#include <future>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "disk_tier.h"
#include "fringe/phase_space/wdf_store.h"
#include "redis_tier.h"

namespace fringe::server {

struct CacheConfig {
  long long memory_bytes = 1LL << 30;
  DiskConfig disk;    // dir empty: no disk tier
  RedisConfig redis;  // url empty: no redis tier
};

struct TierStats {
  std::string name;
  std::int64_t entries = 0, bytes = 0, capacity_bytes = 0;
  std::int64_t hits = 0, misses = 0, evictions = 0, corrupt = 0;
  std::int64_t errors = 0;  // redis: failed commands
  bool available = true;    // redis: reachable now; disk: the folder is writable
  std::string problem;      // why not available
  std::int64_t swept = 0;   // disk: dead writers' temporaries removed
};

struct CacheStatsSnapshot {
  std::vector<TierStats> tiers;
  std::int64_t computations = 0;
  std::int64_t shared_waits = 0;
};

class WdfCache final : public PreparedWdfStore {
 public:
  explicit WdfCache(CacheConfig config);

  Found GetOrCompute(const std::string& key, const std::function<ShearableWdf()>& compute) override;
  // Memory or disk (a file under the key's name; not verified until loaded).
  // Redis is not asked: a network round trip per question.
  bool Holds(const std::string& key) const override;
  // Other prepared objects (a low-rank field's, a scene's 4D WDF): the
  // same tiers, LRU and single flight as the WDFs; on disk and in redis
  // only those with a codec.
  StatusOr<FoundObject> GetOrComputeObject(const std::string& key,
                                           const std::function<StatusOr<Computed>()>& compute,
                                           const ObjectCodec* codec) override;

  CacheStatsSnapshot Stats() const;
  void Clear(bool memory, bool disk, bool redis = false);
  // Whether the redis tier is configured, and reachable now.
  bool has_redis() const { return redis_ != nullptr; }
  bool redis_up() const { return redis_ != nullptr && redis_->up(); }
  // The disk tier (whether configured, on, and why not).
  const DiskTier& disk() const { return disk_tier_; }

  // The file that holds `key` in the disk tier (for tests and tools).
  std::string PathFor(const std::string& key) const;

 private:
  struct Entry {
    std::string key;
    Object object;  // a WDF, or another prepared object (its key's prefix says which)
    std::int64_t bytes = 0;
  };
  // Every object's way through the tiers: memory, then (with a codec) disk
  // and redis, then compute; kept in each tier it was not found in.
  StatusOr<FoundObject> Fetch(const std::string& key,
                              const std::function<StatusOr<Computed>()>& compute,
                              const ObjectCodec* codec);
  // Absent, expired or corrupt (then logged, counted and removed): nullopt.
  std::optional<Computed> LoadFromDisk(const std::string& key, const ObjectCodec& codec);
  // The redis tier: the object if there (waiting while another replica
  // holds the lease), with its entry's bytes in *entry; nullopt otherwise,
  // with *lease set when this caller now holds it.
  std::optional<Computed> LoadFromRedis(const std::string& key, const ObjectCodec& codec,
                                        bool* lease, std::string* entry);
  void StoreInRedis(const std::string& key, const std::string& entry, bool lease);
  void InsertEntry(Entry entry);  // REQUIRES: mu_ held

  CacheConfig config_;
  mutable std::mutex mu_;
  std::list<Entry> lru_;  // most recent first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  std::unordered_map<std::string, std::shared_future<StatusOr<Object>>> in_flight_;
  std::int64_t memory_bytes_ = 0;
  TierStats memory_, disk_, redis_stats_;
  DiskTier disk_tier_;
  std::unique_ptr<RedisTier> redis_;
  std::string owner_;  // this server's name in redis leases
  std::int64_t computations_ = 0, shared_waits_ = 0;
};

}  // namespace fringe::server
