// The server's WDF cache: the core's PreparedWdfStore with two tiers.
//   memory  LRU bounded in bytes (--cache-bytes)
//   disk    content-addressed files under --cache-dir (the lab's embedded
//           default), written to a temporary name and renamed, each holding
//           its full key and a CRC-32 of its payload, verified on load: a
//           corrupt or truncated file is logged, counted, removed and
//           recomputed, never served. The disk tier survives a restart.
// Identical concurrent requests compute once (single flight): the others
// wait for the first and report the tier "shared".
#pragma once

#include <cstdint>
#include <future>
#include <list>
#include <mutex>
#include <string>
#include <unordered_map>

#include "fringe/wdf_store.h"

namespace fringe::server {

struct CacheConfig {
  long long memory_bytes = 1LL << 30;
  std::string dir;  // empty: no disk tier
};

struct TierStats {
  std::string name;
  std::int64_t entries = 0, bytes = 0, capacity_bytes = 0;
  std::int64_t hits = 0, misses = 0, evictions = 0, corrupt = 0;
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

  CacheStatsSnapshot Stats() const;
  void Clear(bool memory, bool disk);

  // The file that holds `key` in the disk tier (for tests and tools).
  std::string PathFor(const std::string& key) const;

 private:
  using Ptr = std::shared_ptr<const ShearableWdf>;
  struct Entry {
    std::string key;
    Ptr wdf;
    std::int64_t bytes = 0;
  };
  Ptr LoadFromDisk(const std::string& key);  // null if absent or corrupt
  void StoreOnDisk(const std::string& key, const ShearableWdf& wdf);
  void InsertInMemory(const std::string& key, Ptr wdf);  // REQUIRES: mu_ held

  CacheConfig config_;
  mutable std::mutex mu_;
  std::list<Entry> lru_;  // most recent first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  std::unordered_map<std::string, std::shared_future<Ptr>> in_flight_;
  std::int64_t memory_bytes_ = 0;
  TierStats memory_, disk_;
  std::int64_t computations_ = 0, shared_waits_ = 0;
};

}  // namespace fringe::server
