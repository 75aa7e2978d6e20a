// Where prepared WDFs live between renders: the hook the server's WDF cache
// implements (memory, disk, ...). The core only asks for a WDF by key and
// says how to compute it; it never sees tiers or files.
//
// Keys are canonical: a schema version, the grating description with every
// number rounded to 9 significant digits, the sampling grid and window, and
// the wavelength and source only when the WDF depends on them (an amplitude
// grating's WDF under a plane wave does not).
#pragma once

#include <concepts>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "fringe/base/status.h"
#include "fringe/phase_space/wdf_projection.h"
#include "fringe/scene/scene.h"

namespace fringe {

inline constexpr int kWdfKeySchema =
    2;  // bump when the WDF or its layout changes (2: compact bands)

// Where a stored WDF came from, for per-request cache reporting.
// kRemote: a tier shared between servers (the server's Redis tier).
enum class StoreTier { kComputed, kMemory, kDisk, kShared, kRemote };
const char* StoreTierName(StoreTier tier);  // "computed", "memory", "disk", "shared", "redis"

class PreparedWdfStore {
 public:
  virtual ~PreparedWdfStore() = default;
  struct Found {
    std::shared_ptr<const ShearableWdf> wdf;
    StoreTier tier = StoreTier::kComputed;
  };
  // The WDF stored under `key`, computing it with `compute` (once, even
  // when several callers ask at the same time) when no tier holds it.
  virtual Found GetOrCompute(const std::string& key,
                             const std::function<ShearableWdf()>& compute) = 0;
  // Whether a tier of this process holds `key` now, without loading or
  // computing it (AUTO weighs a WDF's warm cost where it does). A store
  // that cannot tell cheaply says false.
  virtual bool Holds(const std::string& key) const {
    (void)key;
    return false;
  }

  // Any other prepared object (a low-rank field's factors and slices, keys
  // "lowrank/...", a scene's 4D WDF, "wdf4d/..."), bounded with the WDFs.
  // `compute` returns it and the bytes it holds; its error is returned,
  // never stored. With a codec, a store may also keep it where it outlives
  // the process (the server's disk and Redis tiers, as the WDFs); without,
  // in memory only. This default keeps nothing. (GetOrComputeAs below is
  // the typed way to call it.)
  using Object = std::shared_ptr<const void>;
  struct Computed {
    Object object;
    double bytes = 0;
  };
  struct FoundObject {
    Object object;
    StoreTier tier = StoreTier::kComputed;
  };
  // An object to bytes and back: decode checks every size and says
  // DATA_LOSS for bytes it cannot trust.
  struct ObjectCodec {
    std::function<std::string(const void* object)> encode;
    std::function<StatusOr<Computed>(std::string_view bytes)> decode;
  };
  virtual StatusOr<FoundObject> GetOrComputeObject(
      const std::string& key, const std::function<StatusOr<Computed>()>& compute,
      const ObjectCodec* codec) {
    (void)key;
    (void)codec;
    FRINGE_ASSIGN_OR_RETURN(Computed c, compute());
    return FoundObject{std::move(c.object), StoreTier::kComputed};
  }
};

// A T that can be kept past the process: `std::string Serialize() const`
// and `static StatusOr<T> Deserialize(std::string_view)`.
template <class T>
concept Serializable = requires(const T& t, std::string_view bytes) {
  { t.Serialize() } -> std::same_as<std::string>;
  { T::Deserialize(bytes) } -> std::same_as<StatusOr<T>>;
};

// A Serializable T's codec: its own bytes, and `bytes` for what it holds.
template <Serializable T>
PreparedWdfStore::ObjectCodec CodecOf(std::function<double(const T&)> bytes) {
  return {
      [](const void* object) { return static_cast<const T*>(object)->Serialize(); },
      [bytes = std::move(bytes)](std::string_view data) -> StatusOr<PreparedWdfStore::Computed> {
        FRINGE_ASSIGN_OR_RETURN(T t, T::Deserialize(data));
        auto made = std::make_shared<const T>(std::move(t));
        const double b = bytes(*made);
        return PreparedWdfStore::Computed{std::move(made), b};
      }};
}

// A prepared T under `key` in `store` (computed when absent, or when store
// is null), and where it came from. A key names one type: its prefix. A
// Serializable T may come from (and go to) the tiers that outlive the
// process.
template <class T>
StatusOr<std::pair<std::shared_ptr<const T>, StoreTier>> GetOrComputeAs(
    PreparedWdfStore* store, const std::string& key,
    const std::function<StatusOr<std::shared_ptr<const T>>()>& compute,
    const std::function<double(const T&)>& bytes) {
  if (store == nullptr) {
    FRINGE_ASSIGN_OR_RETURN(std::shared_ptr<const T> made, compute());
    return std::pair{std::move(made), StoreTier::kComputed};
  }
  PreparedWdfStore::ObjectCodec codec;
  if constexpr (Serializable<T>) codec = CodecOf<T>(bytes);
  FRINGE_ASSIGN_OR_RETURN(PreparedWdfStore::FoundObject found,
                          store->GetOrComputeObject(
                              key,
                              [&]() -> StatusOr<PreparedWdfStore::Computed> {
                                FRINGE_ASSIGN_OR_RETURN(std::shared_ptr<const T> made, compute());
                                const double b = bytes(*made);
                                return PreparedWdfStore::Computed{std::move(made), b};
                              },
                              codec.encode ? &codec : nullptr));
  return std::pair{std::static_pointer_cast<const T>(found.object), found.tier};
}

// The simplest store: every WDF in one map in memory, unbounded, one thread
// at a time (the server's WdfCache is the tiered, bounded, concurrent one).
// For tools, benchmarks and tests that want warm renders.
class MemoryWdfStore final : public PreparedWdfStore {
 public:
  Found GetOrCompute(const std::string& key, const std::function<ShearableWdf()>& compute) override;
  bool Holds(const std::string& key) const override {
    return held_.contains(key) || objects_.contains(key);
  }
  StatusOr<FoundObject> GetOrComputeObject(const std::string& key,
                                           const std::function<StatusOr<Computed>()>& compute,
                                           const ObjectCodec* codec) override;
  std::size_t size() const { return held_.size() + objects_.size(); }

 private:
  std::map<std::string, std::shared_ptr<const ShearableWdf>> held_;
  std::map<std::string, Object> objects_;
};

// Canonical text of a grating or source (rounded numbers, fixed order).
std::string CanonicalGrating(const GratingDesc& grating);
std::string CanonicalSource(const SourceDesc& source);
std::string CanonicalElements(const std::vector<ElementDesc>& elements);
std::string CanonicalNumber(double v);  // 9 significant digits, "-0" as "0"

// A 128-bit content hash of `text` as 32 hex digits (two FNV-1a 64 lanes).
std::string ContentHash(std::string_view text);

}  // namespace fringe
