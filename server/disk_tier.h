// The WDF cache's disk tier (--cache-dir): entries as files named by the
// content hash of their key, <dir>/<2 hex>/<hash>.wdf, each written to a
// temporary name and renamed (readers see the old file or the whole new one).
// What the entries mean (the key check, the CRC, the codecs) is wdf_cache's;
// this file pair owns the folder:
//   - at start it creates the folder and writes a probe file there: a folder
//     that cannot be written (/proc/nope, a file in the way, no permission)
//     turns the tier off, with the reason, for the start-up line, /healthz,
//     gRPC health ("fringe.cache.disk") and the cache stats;
//   - it removes the temporaries a killed server left, at start and at each
//     sweep: those of an earlier process with this one's pid (a container's
//     server is pid 1 after each restart), of a process of this host that
//     no longer runs, and any over an hour old (a temporary names its
//     writer's pid, a per-process nonce and the host);
//   - it holds the folder within max_bytes (least recently used first: a read
//     touches the file's time) and removes entries unused for ttl_seconds,
//     at start and after writes (at most one folder scan per writes'
//     worth of a tenth of the bound, or per tenth of the TTL).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>

namespace fringe::server {

struct DiskConfig {
  std::string dir;                   // empty: no disk tier
  long long max_bytes = 16LL << 30;  // the folder's entries, bytes (0: unbounded)
  long long ttl_seconds = 0;         // entries unused this long are removed (0: never)
};

// 100 years: a longer TTL would overflow the file clock's nanoseconds.
inline constexpr long long kMaxTtlSeconds = 100LL * 365 * 24 * 3600;

class DiskTier {
 public:
  explicit DiskTier(DiskConfig config);

  bool configured() const { return !config_.dir.empty(); }
  // Configured and writable.
  bool on() const { return on_; }
  // Why a configured tier is off ("--cache-dir /x: Permission denied"; ""
  // when on or not configured).
  const std::string& problem() const { return problem_; }
  const DiskConfig& config() const { return config_; }

  std::string PathFor(const std::string& hash) const;
  bool Holds(const std::string& hash) const;
  // The entry's bytes (and its use recorded), or nullopt when absent or
  // expired (then removed).
  std::optional<std::string> Read(const std::string& hash);
  // Best effort: a failure is logged and the entry served from memory.
  void Write(const std::string& hash, const std::string& entry);
  void Remove(const std::string& hash);  // a corrupt entry
  void Clear();

  struct Usage {
    std::int64_t entries = 0, bytes = 0;
    std::int64_t evictions = 0;  // removed for the size bound or the TTL
    std::int64_t swept = 0;      // temporaries of killed writers removed
  };
  Usage usage() const;

 private:
  // Removes dead writers' temporaries, expired entries, then the least
  // recently used until within the bound. REQUIRES: sweep_mu_ held, mu_ not.
  void Sweep();
  bool Expired(std::filesystem::file_time_type used) const;

  DiskConfig config_;
  bool on_ = false;
  std::string problem_;
  std::mutex sweep_mu_;                   // one sweep (or clear) at a time
  mutable std::mutex mu_;                 // the counters
  std::int64_t bytes_ = 0, entries_ = 0;  // as of the last sweep, plus writes since
  std::int64_t written_since_sweep_ = 0;
  std::chrono::steady_clock::time_point last_sweep_;
  std::int64_t evictions_ = 0, swept_ = 0;
};

}  // namespace fringe::server
