#include "fringe/base/scratch_pool.h"

#include <algorithm>
#include <atomic>
#include <list>
#include <mutex>
#include <new>

#include <malloc.h>

namespace fringe {
namespace {

std::atomic<std::size_t> g_bound{std::size_t{256} << 20};

struct Pool {
  std::mutex mu;
  std::list<AlignedVector<Complex>> idle;  // front: most recently returned
  std::size_t bytes = 0;

  static std::size_t BytesOf(const AlignedVector<Complex>& v) {
    return v.capacity() * sizeof(Complex);
  }
  // REQUIRES: mu held. Drops the least recently returned until within `bound`.
  void Trim(std::size_t bound) {
    while (bytes > bound && !idle.empty()) {
      bytes -= BytesOf(idle.back());
      idle.pop_back();
    }
  }
};

Pool& Shared() {
  static auto* const pool = new Pool;  // never destroyed: renders may run at exit
  return *pool;
}

}  // namespace

ScratchBuffer::ScratchBuffer(std::size_t n) {
  Pool& pool = Shared();
  {
    std::lock_guard lock(pool.mu);
    auto best = pool.idle.end();
    // The smallest that holds n, and not over twice n: a small request
    // taking a large window would leave a large render to fault in new pages.
    for (auto it = pool.idle.begin(); it != pool.idle.end(); ++it) {
      if (it->capacity() >= n && it->capacity() <= 2 * std::max<std::size_t>(n, 1) &&
          (best == pool.idle.end() || it->capacity() < best->capacity())) {
        best = it;
      }
    }
    if (best != pool.idle.end()) {
      pool.bytes -= Pool::BytesOf(*best);
      samples_ = std::move(*best);
      pool.idle.erase(best);
    }
  }
  // Within its capacity a resize allocates nothing (new elements are
  // zeroed; a reused buffer keeps whatever it held).
  samples_.resize(n);
}

ScratchBuffer::~ScratchBuffer() {
  if (samples_.capacity() == 0) return;  // moved from
  Pool& pool = Shared();
  const std::size_t bound = g_bound.load();
  if (Pool::BytesOf(samples_) > bound) return;  // freed here
  std::lock_guard lock(pool.mu);
  try {
    pool.idle.push_front(std::move(samples_));
  } catch (const std::bad_alloc&) {
    return;  // (no memory for the list's node: the buffer is freed instead)
  }
  pool.bytes += Pool::BytesOf(pool.idle.front());
  pool.Trim(bound);
}

void SetScratchPoolBytes(std::size_t bytes) {
  g_bound = bytes;
  Pool& pool = Shared();
  std::lock_guard lock(pool.mu);
  pool.Trim(bytes);
}

void ConfigureRenderMemory(std::size_t scratch_bytes) {
  mallopt(M_MMAP_THRESHOLD, 4 << 20);
  // (Twice that, glibc's own ratio: a fixed threshold had left the trim at
  // 128 KiB, and a sweep's threads faulted their planes' pages in afresh.)
  mallopt(M_TRIM_THRESHOLD, 8 << 20);
  SetScratchPoolBytes(scratch_bytes);
}

std::size_t ScratchPoolIdleBytes() {
  Pool& pool = Shared();
  std::lock_guard lock(pool.mu);
  return pool.bytes;
}

}  // namespace fringe
