#include "wdf_cache.h"

#include <spdlog/spdlog.h>
#include <unistd.h>
#include <zlib.h>

#include <cstring>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>

namespace fringe::server {
namespace {

constexpr char kMagic[8] = {'F', 'R', 'C', 'A', 'C', 'H', 'E', '1'};
constexpr std::size_t kHeader = sizeof kMagic + 4 + 4 + 8 + 8;  // magic schema crc key payload

std::uint32_t Crc(std::string_view data) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths: feed it in pieces.
  for (std::size_t at = 0; at < data.size(); at += 1u << 30) {
    const std::size_t n = std::min<std::size_t>(1u << 30, data.size() - at);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data.data() + at), static_cast<uInt>(n));
  }
  return static_cast<std::uint32_t>(crc);
}

template <typename T>
void Put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <typename T>
T Get(const std::string& in, std::size_t at) {
  T v;
  std::memcpy(&v, in.data() + at, sizeof v);
  return v;
}

// An entry as the disk and redis tiers hold it: magic, schema, CRC-32 of the
// payload, the lengths, the full key, the payload (the object's codec's:
// ShearableWdf::Serialize for a WDF).
std::string EncodeEntry(const std::string& key, const std::string& payload) {
  std::string out(kMagic, sizeof kMagic);
  out.reserve(kHeader + key.size() + payload.size());
  Put(&out, static_cast<std::uint32_t>(kWdfKeySchema));
  Put(&out, Crc(payload));
  Put(&out, static_cast<std::uint64_t>(key.size()));
  Put(&out, static_cast<std::uint64_t>(payload.size()));
  out += key;
  out += payload;
  return out;
}

// The entry's object, or why it is not to be trusted (DATA_LOSS).
StatusOr<PreparedWdfStore::Computed> DecodeEntry(const std::string& key, const std::string& data,
                                                 const PreparedWdfStore::ObjectCodec& codec) {
  if (data.size() < kHeader || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0) {
    return DataLossError("bad header");
  }
  const auto schema = Get<std::uint32_t>(data, 8);
  const auto crc = Get<std::uint32_t>(data, 12);
  const auto key_len = Get<std::uint64_t>(data, 16);
  const auto payload_len = Get<std::uint64_t>(data, 24);
  if (schema != static_cast<std::uint32_t>(kWdfKeySchema)) return DataLossError("old schema");
  if (key_len > data.size() || payload_len != data.size() - kHeader - key_len) {
    return DataLossError("truncated");
  }
  if (data.compare(kHeader, key_len, key) != 0) return DataLossError("holds another key");
  const std::string_view payload(data.data() + kHeader + key_len, payload_len);
  if (Crc(payload) != crc) return DataLossError("checksum mismatch");
  // (A decoder that throws, as on an allocation its sizes ask for, is as
  // corrupt as one that says so: the entry is removed and recomputed.)
  try {
    StatusOr<PreparedWdfStore::Computed> object = codec.decode(payload);
    if (!object.ok()) return DataLossError(object.status().message());
    return object;
  } catch (const std::exception& e) {
    return DataLossError(std::string("undecodable: ") + e.what());
  }
}

// A WDF's codec: its own Serialize, and the bytes it holds.
const PreparedWdfStore::ObjectCodec& WdfCodec() {
  static const PreparedWdfStore::ObjectCodec codec = CodecOf<ShearableWdf>(
      [](const ShearableWdf& wdf) { return static_cast<double>(wdf.bytes()); });
  return codec;
}

std::string OwnerName() {
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(getpid()) + ":" +
         std::to_string(std::random_device{}());
}

}  // namespace

WdfCache::WdfCache(CacheConfig config)
    : config_(std::move(config)), disk_tier_(config_.disk), owner_(OwnerName()) {
  redis_stats_.name = "redis";
  if (!config_.redis.url.empty()) {
    StatusOr<std::unique_ptr<RedisTier>> tier = RedisTier::Create(config_.redis);
    if (tier.ok()) {
      redis_ = std::move(*tier);
    } else {
      spdlog::error("{}: no redis tier", tier.status().message());
    }
  }
  memory_.name = "memory";
  memory_.capacity_bytes = config_.memory_bytes;
  disk_.name = "disk";
  disk_.capacity_bytes = config_.disk.max_bytes;
  disk_.available = disk_tier_.on();
  disk_.problem = disk_tier_.problem();
}

std::string WdfCache::PathFor(const std::string& key) const {
  return disk_tier_.PathFor(ContentHash(key));
}

bool WdfCache::Holds(const std::string& key) const {
  {
    std::lock_guard lock(mu_);
    if (index_.contains(key)) return true;
  }
  return disk_tier_.Holds(ContentHash(key));
}

std::optional<PreparedWdfStore::Computed> WdfCache::LoadFromDisk(const std::string& key,
                                                                 const ObjectCodec& codec) {
  const std::string hash = ContentHash(key);
  const std::optional<std::string> data = disk_tier_.Read(hash);
  if (!data) return std::nullopt;
  StatusOr<Computed> object = DecodeEntry(key, *data, codec);
  if (object.ok()) return std::move(*object);
  spdlog::warn("cache file {} is corrupt ({}): removed, recomputing", disk_tier_.PathFor(hash),
               object.status().message());
  disk_tier_.Remove(hash);
  std::lock_guard lock(mu_);
  ++disk_.corrupt;
  return std::nullopt;
}

std::optional<PreparedWdfStore::Computed> WdfCache::LoadFromRedis(const std::string& key,
                                                                  const ObjectCodec& codec,
                                                                  bool* lease, std::string* entry) {
  *lease = false;
  if (!redis_) return std::nullopt;
  const std::string hash = ContentHash(key);
  // Another replica computing it holds the lease: wait for its entry (up to
  // the lease's life), then compute anyway.
  const auto give_up = std::chrono::steady_clock::now() +
                       std::chrono::seconds(std::max(1, config_.redis.lease_seconds));
  for (bool waited = false;; waited = true) {
    std::string value;
    const RedisTier::Outcome o = redis_->Get(hash, &value);
    if (o == RedisTier::Outcome::kHit) {
      StatusOr<std::string> raw = Decompress(value);
      StatusOr<Computed> object = raw.ok() ? DecodeEntry(key, *raw, codec) : raw.status();
      std::lock_guard lock(mu_);
      if (object.ok()) {
        ++redis_stats_.hits;
        if (waited) ++shared_waits_;
        *entry = std::move(*raw);
        return std::move(*object);
      }
      ++redis_stats_.corrupt;
      spdlog::warn("redis entry for {} is corrupt ({}): recomputing", hash,
                   object.status().message());
    }
    if (o == RedisTier::Outcome::kDown) return std::nullopt;
    if (redis_->TryLease(hash, owner_)) {
      *lease = true;
      std::lock_guard lock(mu_);
      ++redis_stats_.misses;
      return std::nullopt;
    }
    if (std::chrono::steady_clock::now() > give_up) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void WdfCache::StoreInRedis(const std::string& key, const std::string& entry, bool lease) {
  if (!redis_) return;
  const std::string hash = ContentHash(key);
  redis_->Set(hash, Compress(entry));
  if (lease) redis_->Release(hash, owner_);
}

void WdfCache::InsertEntry(Entry entry) {
  if (entry.bytes > config_.memory_bytes || index_.count(entry.key) != 0) return;
  memory_bytes_ += entry.bytes;
  const std::string key = entry.key;
  lru_.push_front(std::move(entry));
  index_[key] = lru_.begin();
  while (memory_bytes_ > config_.memory_bytes && !lru_.empty()) {
    memory_bytes_ -= lru_.back().bytes;
    index_.erase(lru_.back().key);
    lru_.pop_back();
    ++memory_.evictions;
  }
}

StatusOr<PreparedWdfStore::FoundObject> WdfCache::Fetch(
    const std::string& key, const std::function<StatusOr<Computed>()>& compute,
    const ObjectCodec* codec) {
  std::promise<StatusOr<Object>> promise;
  {
    std::unique_lock lock(mu_);
    if (auto it = index_.find(key); it != index_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second);
      ++memory_.hits;
      return FoundObject{it->second->object, StoreTier::kMemory};
    }
    ++memory_.misses;
    if (auto it = in_flight_.find(key); it != in_flight_.end()) {
      std::shared_future<StatusOr<Object>> wait = it->second;
      ++shared_waits_;
      lock.unlock();
      FRINGE_ASSIGN_OR_RETURN(Object shared, wait.get());
      return FoundObject{std::move(shared), StoreTier::kShared};
    }
    in_flight_[key] = promise.get_future().share();
  }
  auto settle = [&](StatusOr<Object> result) {  // REQUIRES: mu_ held
    promise.set_value(std::move(result));
    in_flight_.erase(key);
  };
  StoreTier tier = StoreTier::kDisk;
  std::optional<Computed> got;
  try {
    bool lease = false;
    if (codec != nullptr) {
      got = LoadFromDisk(key, *codec);
      {
        std::lock_guard lock(mu_);
        if (disk_tier_.on()) ++(got ? disk_.hits : disk_.misses);
      }
      if (!got) {
        std::string entry;
        got = LoadFromRedis(key, *codec, &lease, &entry);
        if (got) {
          tier = StoreTier::kRemote;
          disk_tier_.Write(ContentHash(key), entry);
        }
      }
    }
    if (!got) {
      tier = StoreTier::kComputed;
      StatusOr<Computed> made = StatusOr<Computed>(InternalError("not computed"));
      try {
        made = compute();
      } catch (...) {
        if (lease) redis_->Release(ContentHash(key), owner_);
        throw;
      }
      if (!made.ok()) {
        if (lease) redis_->Release(ContentHash(key), owner_);
        std::lock_guard lock(mu_);
        settle(made.status());
        return made.status();
      }
      {
        std::lock_guard lock(mu_);
        ++computations_;
      }
      // Kept where it outlives the process: best effort (what was computed
      // is served even if it cannot be written), the lease released either way.
      if (codec != nullptr && (disk_tier_.on() || redis_ != nullptr)) {
        try {
          const std::string entry = EncodeEntry(key, codec->encode(made->object.get()));
          disk_tier_.Write(ContentHash(key), entry);
          StoreInRedis(key, entry, lease);
          lease = false;
        } catch (const std::exception& e) {
          spdlog::warn("cache entry for {} not kept past memory: {}", ContentHash(key), e.what());
        }
      }
      if (lease) redis_->Release(ContentHash(key), owner_);
      got = std::move(*made);
    }
  } catch (...) {
    std::lock_guard lock(mu_);
    promise.set_exception(std::current_exception());
    in_flight_.erase(key);
    throw;
  }
  std::lock_guard lock(mu_);
  InsertEntry({key, got->object, static_cast<std::int64_t>(got->bytes + key.size() + 256)});
  settle(got->object);
  return FoundObject{std::move(got->object), tier};
}

PreparedWdfStore::Found WdfCache::GetOrCompute(const std::string& key,
                                               const std::function<ShearableWdf()>& compute) {
  StatusOr<FoundObject> found = Fetch(
      key,
      [&]() -> StatusOr<Computed> {
        auto wdf = std::make_shared<const ShearableWdf>(compute());
        const double b = wdf->bytes();
        return Computed{std::move(wdf), b};
      },
      &WdfCodec());
  // A WDF's compute reports failure by throwing (passed on above), so only
  // a waiter on another kind of object under the same key could see an
  // error: keys name their type, so none does.
  if (!found.ok()) throw std::runtime_error(found.status().ToString());
  return {std::static_pointer_cast<const ShearableWdf>(found->object), found->tier};
}

StatusOr<PreparedWdfStore::FoundObject> WdfCache::GetOrComputeObject(
    const std::string& key, const std::function<StatusOr<Computed>()>& compute,
    const ObjectCodec* codec) {
  return Fetch(key, compute, codec);
}

CacheStatsSnapshot WdfCache::Stats() const {
  CacheStatsSnapshot s;
  {
    std::lock_guard lock(mu_);
    TierStats m = memory_;
    m.entries = static_cast<std::int64_t>(lru_.size());
    m.bytes = memory_bytes_;
    s.tiers.push_back(m);
    s.computations = computations_;
    s.shared_waits = shared_waits_;
    if (disk_tier_.configured()) s.tiers.push_back(disk_);
  }
  if (redis_) {
    TierStats r;
    {
      std::lock_guard lock(mu_);
      r = redis_stats_;
    }
    r.errors = redis_->errors();
    r.available = redis_->up();
    s.tiers.push_back(r);
  }
  if (disk_tier_.configured()) {
    TierStats& d = s.tiers[1];
    const DiskTier::Usage u = disk_tier_.usage();
    d.entries = u.entries;
    d.bytes = u.bytes;
    d.evictions = u.evictions;
    d.swept = u.swept;
  }
  return s;
}

void WdfCache::Clear(bool memory, bool disk, bool redis) {
  if (redis && redis_) redis_->Clear();
  if (memory) {
    std::lock_guard lock(mu_);
    lru_.clear();
    index_.clear();
    memory_bytes_ = 0;
  }
  if (disk) disk_tier_.Clear();
}

}  // namespace fringe::server
