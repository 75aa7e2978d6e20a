// A memo of the last few values computed, shared between threads: what a
// warm render would otherwise recompute on every request (a chirp-z axis,
// a light band, a source's coherence error). A handful of entries, looked
// up in order; the least recently used is dropped first.
//
// Keep one as a never-destroyed static (`static auto* const memo = new
// RecentCache<K, V>(16);`): a server's threads may render while it exits.
#pragma once

#include <algorithm>
#include <cstddef>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

namespace fringe {

template <class Key, class Value>
class RecentCache {
 public:
  explicit RecentCache(std::size_t capacity) : capacity_(capacity) {}

  // The value kept under `key`, else make()'s, kept. make runs unlocked:
  // two threads missing the same key at once both make it, and the first
  // kept is the one both return.
  template <class Make>
  Value GetOr(const Key& key, Make make) {
    if (std::optional<Value> held = Find(key)) return *std::move(held);
    Value made = make();
    const std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [k, v] : kept_)
      if (k == key) return v;
    if (kept_.size() >= capacity_) kept_.erase(kept_.begin());
    kept_.emplace_back(key, made);
    return made;
  }

  std::optional<Value> Find(const Key& key) {
    const std::lock_guard<std::mutex> lock(mu_);
    for (std::size_t i = 0; i < kept_.size(); ++i) {
      if (kept_[i].first == key) {
        // Most recent last.
        std::rotate(kept_.begin() + static_cast<std::ptrdiff_t>(i),
                    kept_.begin() + static_cast<std::ptrdiff_t>(i) + 1, kept_.end());
        return kept_.back().second;
      }
    }
    return std::nullopt;
  }

 private:
  std::mutex mu_;
  std::size_t capacity_;
  std::vector<std::pair<Key, Value>> kept_;  // least recent first
};

}  // namespace fringe
