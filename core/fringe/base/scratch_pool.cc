#include "fringe/base/scratch_pool.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <limits>
#include <list>
#include <mutex>
#include <new>
#include <type_traits>
#include <vector>

#include <malloc.h>

namespace fringe {
namespace {

std::atomic<std::size_t> g_bound{std::size_t{256} << 20};

// An image's buffers under 1 MiB are cheap to allocate afresh (and not
// worth a lock); a solver's windows are pooled at any size.
template <class V>
constexpr std::size_t kPooledBytes =
    std::is_same_v<V, AlignedVector<Complex>> ? 0 : std::size_t{1} << 20;

template <class V>
std::size_t BytesOf(const V& v) {
  return v.capacity() * sizeof(typename V::value_type);
}

template <class V>
struct Idle {
  std::uint64_t returned;  // when, in give-backs
  V buffer;
};

// One lock and one bound over the three kinds: solver windows (complex),
// an image's planes (double) and its pixels (float); over the bound the
// least recently returned of any kind goes first.
struct Pools {
  std::mutex mu;
  std::list<Idle<AlignedVector<Complex>>> complex;  // each: front most recently returned
  std::list<Idle<std::vector<double>>> doubles;
  std::list<Idle<std::vector<float>>> floats;
  std::size_t bytes = 0;
  std::uint64_t returns = 0;

  template <class V>
  std::list<Idle<V>>& Of() {
    if constexpr (std::is_same_v<V, AlignedVector<Complex>>) {
      return complex;
    } else if constexpr (std::is_same_v<V, std::vector<double>>) {
      return doubles;
    } else {
      return floats;
    }
  }
  // REQUIRES: mu held. Drops the least recently returned until within `bound`.
  void Trim(std::size_t bound) {
    constexpr std::uint64_t kNone = ~std::uint64_t{0};
    while (bytes > bound) {
      const std::uint64_t c = complex.empty() ? kNone : complex.back().returned;
      const std::uint64_t d = doubles.empty() ? kNone : doubles.back().returned;
      const std::uint64_t f = floats.empty() ? kNone : floats.back().returned;
      if (c == kNone && d == kNone && f == kNone) return;
      if (c <= d && c <= f) {
        bytes -= BytesOf(complex.back().buffer);
        complex.pop_back();
      } else if (d <= f) {
        bytes -= BytesOf(doubles.back().buffer);
        doubles.pop_back();
      } else {
        bytes -= BytesOf(floats.back().buffer);
        floats.pop_back();
      }
    }
  }
};

Pools& Shared() {
  static auto* const pools = new Pools;  // never destroyed: renders may run at exit
  return *pools;
}

// An idle buffer of n elements (its contents unspecified), else a new one.
template <class V>
V Take(std::size_t n) {
  V v;
  if (n * sizeof(typename V::value_type) >= kPooledBytes<V>) {
    Pools& pools = Shared();
    std::lock_guard lock(pools.mu);
    std::list<Idle<V>>& idle = pools.Of<V>();
    auto best = idle.end();
    // The smallest that holds n, and not over twice n: a small request
    // taking a large buffer would leave a large render to fault in new pages.
    for (auto it = idle.begin(); it != idle.end(); ++it) {
      const std::size_t capacity = it->buffer.capacity();
      if (capacity >= n && capacity <= 2 * std::max<std::size_t>(n, 1) &&
          (best == idle.end() || capacity < best->buffer.capacity())) {
        best = it;
      }
    }
    if (best != idle.end()) {
      pools.bytes -= BytesOf(best->buffer);
      v = std::move(best->buffer);
      idle.erase(best);
    }
  }
  // Within its capacity a resize allocates nothing (new elements are
  // zeroed; a reused buffer keeps whatever it held).
  v.resize(n);
  return v;
}

template <class V>
void GiveBackTo(V&& v) {
  const std::size_t bytes = BytesOf(v);
  if (bytes < kPooledBytes<V>) {
    v = V();  // freed here
    return;
  }
#ifndef NDEBUG
  // Debug and sanitizer builds: a taker that reads before it writes sees NaN.
  if constexpr (!std::is_same_v<V, AlignedVector<Complex>>) {
    std::fill(v.begin(), v.end(), std::numeric_limits<typename V::value_type>::quiet_NaN());
  }
#endif
  Pools& pools = Shared();
  std::lock_guard lock(pools.mu);
  const std::size_t bound = g_bound.load();
  if (bytes > bound) {
    v = V();
    return;
  }
  std::list<Idle<V>>& idle = pools.Of<V>();
  try {
    idle.push_front(Idle<V>{++pools.returns, std::move(v)});
  } catch (const std::bad_alloc&) {
    return;  // (no memory for the list's node: the buffer is freed instead)
  }
  pools.bytes += bytes;
  pools.Trim(bound);
}

}  // namespace

ScratchBuffer::ScratchBuffer(std::size_t n) : samples_(Take<AlignedVector<Complex>>(n)) {}

ScratchBuffer::~ScratchBuffer() {
  if (samples_.capacity() > 0) GiveBackTo(std::move(samples_));  // (0: moved from)
}

std::vector<double> TakeDoubles(std::size_t n) { return Take<std::vector<double>>(n); }
std::vector<float> TakeFloats(std::size_t n) { return Take<std::vector<float>>(n); }
void GiveBack(std::vector<double>&& v) { GiveBackTo(std::move(v)); }
void GiveBack(std::vector<float>&& v) { GiveBackTo(std::move(v)); }

void SetScratchPoolBytes(std::size_t bytes) {
  g_bound = bytes;
  Pools& pools = Shared();
  std::lock_guard lock(pools.mu);
  pools.Trim(bytes);
}

void ConfigureRenderMemory(std::size_t scratch_bytes) {
  mallopt(M_MMAP_THRESHOLD, 4 << 20);
  // (Twice that, glibc's own ratio: a fixed threshold had left the trim at
  // 128 KiB, and a sweep's threads faulted their planes' pages in afresh.)
  mallopt(M_TRIM_THRESHOLD, 8 << 20);
  SetScratchPoolBytes(scratch_bytes);
}

std::size_t ScratchPoolIdleBytes() {
  Pools& pools = Shared();
  std::lock_guard lock(pools.mu);
  return pools.bytes;
}

}  // namespace fringe
