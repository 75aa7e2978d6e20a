#include "fringe/base/scratch_pool.h"

#include <algorithm>
#include <atomic>
#include <list>
#include <mutex>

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
    for (auto it = pool.idle.begin(); it != pool.idle.end(); ++it) {
      if (it->capacity() >= n && (best == pool.idle.end() || it->capacity() < best->capacity())) {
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
  pool.bytes += Pool::BytesOf(samples_);
  pool.idle.push_front(std::move(samples_));
  pool.Trim(bound);
}

void SetScratchPoolBytes(std::size_t bytes) {
  g_bound = bytes;
  Pool& pool = Shared();
  std::lock_guard lock(pool.mu);
  pool.Trim(bytes);
}

std::size_t ScratchPoolIdleBytes() {
  Pool& pool = Shared();
  std::lock_guard lock(pool.mu);
  return pool.bytes;
}

}  // namespace fringe
